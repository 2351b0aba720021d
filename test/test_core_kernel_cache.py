"""A read-only install tree plans, and the compiled kernels are cached in the user's cache
directory instead of beside the source (issue 19, item 3; ``kernels.cache_directory``;
docs/setup.md, "Compiled kernels").

One subprocess: a copy of the package made read-only, HOME pointing into a fresh temporary
directory (so the kernels are compiled cold: this test takes as long as one compilation), and
``python -m terrain_planner plan --json`` run from it.  Root ignores permission bits, so a child of
root runs without the capabilities that let it (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, CAP_FOWNER).
"""
import ctypes
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import terrain_planner

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "config" / "scenarios" / "exp2_large_area.yaml"
#: prctl(2): drop a capability from the bounding set, so that the exec'd child (root) lacks it.
PR_CAPBSET_DROP = 24
CAPS_THAT_IGNORE_PERMISSIONS = (1, 2, 3)   # CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, CAP_FOWNER

#: Runs the command line from the copy; fails unless the package really came from there.
CHILD = """
import sys
import terrain_planner
assert terrain_planner.__file__.startswith(sys.argv[1]), terrain_planner.__file__
from terrain_planner.cli import main
sys.exit(main(["plan", sys.argv[2], "--json"]))
"""


def _set_tree_mode(top: Path, directories: int, files: int) -> None:
    for path, dirs, names in os.walk(top):
        os.chmod(path, directories)
        for name in names:
            os.chmod(os.path.join(path, name), files)


def _without_root_overrides() -> None:
    """preexec_fn: the child keeps root but has to respect permission bits."""
    libc = ctypes.CDLL(None, use_errno=True)
    for cap in CAPS_THAT_IGNORE_PERMISSIONS:
        if libc.prctl(PR_CAPBSET_DROP, cap, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), f"prctl(PR_CAPBSET_DROP, {cap})")


def test_a_read_only_install_plans_and_caches_its_kernels_in_the_users_cache():
    """~/.cache/terrain_planner/numba-<hash of the kernel sources>/, nothing in the tree."""
    base = Path(tempfile.mkdtemp(prefix="tp_readonly_"))
    site, home = base / "site", base / "home"
    copy = site / "terrain_planner"
    try:
        shutil.copytree(Path(terrain_planner.__file__).parent, copy,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        _set_tree_mode(site, 0o555, 0o444)
        home.mkdir()
        env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME")}
        env.update(HOME=str(home), PYTHONPATH=os.pathsep.join(filter(None, [str(site), env.get("PYTHONPATH")])))
        extra = dict(preexec_fn=_without_root_overrides) if os.geteuid() == 0 else {}
        done = subprocess.run([sys.executable, "-c", CHILD, str(copy), str(SCENARIO)], capture_output=True,
                              text=True, timeout=600, cwd=base, env=env, **extra)
        assert done.returncode == 0, (done.stdout[-2000:], done.stderr[-2000:])
        out = json.loads(done.stdout)
        assert out["found"] and out["kernels_warm_up_s"] > 0.0
        assert not [p for p in copy.rglob("*") if p.suffix in (".nbi", ".nbc")], "wrote into the read-only tree"
        cached = list(home.rglob("*.nbi"))
        assert cached, f"no numba cache under {home}: {sorted(str(p) for p in home.rglob('*'))[:20]}"
        assert all(p.parent.parent == home / ".cache" / "terrain_planner" and p.parent.name.startswith("numba-")
                   for p in cached), cached
    finally:
        if site.exists():
            _set_tree_mode(site, 0o755, 0o644)
        shutil.rmtree(base, ignore_errors=True)
