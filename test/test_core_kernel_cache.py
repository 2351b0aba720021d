"""A read-only install tree plans, and the compiled kernels are cached in the user's cache
directory instead of beside the source (issue 19, item 3; ``kernels.cache_directory``;
docs/setup.md, "Compiled kernels").

One subprocess: a copy of the package made read-only, HOME pointing into a fresh temporary
directory whose cache holds this process's kernels but one, and ``python -m terrain_planner plan
--json`` run from it, then that one kernel (compiled and saved in HOME's cache).  Root ignores permission bits, so a child of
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

#: Runs the command line from the copy (fails unless the package really came from there), then one
#: kernel whose cache the test removed, so that it is compiled and saved where the copy keeps its cache.
CHILD = """
import sys
import numpy as np
import terrain_planner
assert terrain_planner.__file__.startswith(sys.argv[1]), terrain_planner.__file__
from terrain_planner.cli import main
code = main(["plan", sys.argv[2], "--json"])
from terrain_planner.kernels.geometry import pairwise_sum
assert pairwise_sum(np.ones(3), 0, 3) == 3.0
sys.exit(code)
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
    """~/.cache/terrain_planner/numba-<hash of the kernel sources>/, nothing in the tree.

    The user's cache starts as a copy of this process's, less one kernel: the child loads the rest
    (a cold compile of everything would take ~20 s) and must compile and save that one there.
    """
    from terrain_planner import kernels

    kernels.warm_up()
    base = Path(tempfile.mkdtemp(prefix="tp_readonly_"))
    site, home = base / "site", base / "home"
    copy = site / "terrain_planner"
    try:
        shutil.copytree(Path(terrain_planner.__file__).parent, copy,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        _set_tree_mode(site, 0o555, 0o444)
        seeded = home / ".cache" / "terrain_planner" / kernels.cache_directory().name
        shutil.copytree(kernels.cache_directory(), seeded)
        for stale in seeded.glob("geometry.pairwise_sum-*"):
            stale.unlink()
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
        assert list(seeded.glob("geometry.pairwise_sum-*.nbi")), f"not saved in {seeded}: {sorted(seeded.iterdir())[:20]}"
        assert all(p.parent.parent == home / ".cache" / "terrain_planner" and p.parent.name.startswith("numba-")
                   for p in cached), cached
    finally:
        if site.exists():
            _set_tree_mode(site, 0o755, 0o644)
        shutil.rmtree(base, ignore_errors=True)
