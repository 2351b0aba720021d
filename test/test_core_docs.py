"""README and docs/ against the tree (issue 18 item 8): README stays short, every relative link
resolves, and the module tables name every module file of the core and nothing else.

The module tables are README's "## Layout" and docs/architecture.md's "## Modules": a table whose
first column holds backticked names.  A name ending in ``.py`` is a module, relative to the core
package (``world.py``, ``ros/node.py``, ``steering/cc.py``); a name ending in ``/`` is a directory
of the repository or of the package.  Every module file that holds code must be named; an
``__init__.py`` with nothing but a docstring need not be.  No ROS here.
"""

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "terrain_planner" / "terrain_planner"
README = ROOT / "README.md"
DOCS = ROOT / "docs"
ARCHITECTURE = DOCS / "architecture.md"

#: The issue's bound on README's length [lines].
MAX_README_LINES = 400

LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)\)")
FENCE = re.compile(r"^\s*(```|~~~)")
CODE_SPAN = re.compile(r"`[^`]*`")


def prose_lines(text: str):
    """(line number, line) outside fenced code blocks, with inline code spans blanked."""
    fenced = False
    for number, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            yield number, CODE_SPAN.sub("``", line)


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = CODE_SPAN.sub(lambda m: m.group(0)[1:-1], heading.strip().lstrip("#").strip()).lower()
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def anchors(text: str) -> set:
    """Every heading anchor of a Markdown text (repeats numbered -1, -2, ... as GitHub does)."""
    seen: dict = {}
    out = set()
    for _, line in prose_lines(text):
        if re.match(r"^#{1,6} ", line):
            base = slug(line)
            n = seen.get(base, 0)
            seen[base] = n + 1
            out.add(base if n == 0 else f"{base}-{n}")
    return out


def broken_links(path: Path, text: str) -> list:
    """Relative links of a Markdown file that name no file, or no heading of the file they name."""
    bad = []
    for number, line in prose_lines(text):
        for target in LINK.findall(line):
            if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
                continue
            file_part, _, anchor = target.partition("#")
            if not file_part:  # an anchor in this file
                if anchor not in anchors(text):
                    bad.append(f"{path.name}:{number}: {target} (no such heading)")
                continue
            dest = (path.parent / file_part).resolve()
            if not dest.exists():
                bad.append(f"{path.name}:{number}: {target} (no such file)")
            elif anchor and dest.suffix == ".md" and anchor not in anchors(dest.read_text()):
                bad.append(f"{path.name}:{number}: {target} (no heading #{anchor} in {dest.name})")
    return bad


def table_names(text: str, heading: str) -> list:
    """The backticked names in the first column of the first table under ``heading``."""
    lines = text.splitlines()
    assert heading in lines, f"no {heading!r} heading"
    names, in_table = [], False
    for line in lines[lines.index(heading) + 1:]:
        if line.startswith("#"):
            break
        if line.startswith("|"):
            in_table = True
            first = line.split("|")[1]
            names += re.findall(r"`([^`]+)`", first)
        elif in_table:
            break
    assert names, f"no table with backticked names under {heading!r}"
    return names


def module_files(package: Path = PACKAGE) -> set:
    """Every module of the package that holds code, as a path relative to it."""
    out = set()
    for path in package.rglob("*.py"):
        if "__pycache__" in path.parts:
            continue
        body = ast.parse(path.read_text()).body
        if path.name == "__init__.py" and all(
                isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) for node in body):
            continue  # empty, or a docstring only
        out.add(path.relative_to(package).as_posix())
    return out


def table_problems(names: list, modules: set, root: Path = ROOT, package: Path = PACKAGE) -> list:
    """What a module table gets wrong: modules it leaves out, names that are not in the tree."""
    named = {n for n in names if n.endswith(".py")}
    problems = [f"module {m} is not in the table" for m in sorted(modules - named)]
    problems += [f"{n} is in the table but not a module of the package" for n in sorted(named - modules)]
    for n in names:
        if n.endswith("/") and not ((root / n).is_dir() or (package / n).is_dir()):
            problems.append(f"{n} is in the table but not a directory")
    return problems


# --------------------------------------------------------------------------- the checks


def test_readme_is_short():
    lines = README.read_text().splitlines()
    assert len(lines) <= MAX_README_LINES, f"README.md has {len(lines)} lines, more than {MAX_README_LINES}"


def test_every_relative_link_resolves():
    files = [README, *sorted(DOCS.glob("*.md"))]
    assert ARCHITECTURE in files
    bad = [b for f in files for b in broken_links(f, f.read_text())]
    assert not bad, "\n".join(bad)


def test_readme_links_every_doc():
    linked = {Path(t.partition("#")[0]).name for _, line in prose_lines(README.read_text())
              for t in LINK.findall(line) if t.startswith("docs/")}
    missing = sorted(p.name for p in DOCS.glob("*.md") if p.name not in linked)
    assert not missing, f"docs/ files README does not link: {missing}"


def test_readme_layout_matches_the_tree():
    problems = table_problems(table_names(README.read_text(), "## Layout"), module_files())
    assert not problems, "README.md ## Layout:\n" + "\n".join(problems)


def test_architecture_modules_match_the_tree():
    names = table_names(ARCHITECTURE.read_text(), "## Modules")
    modules = module_files()
    assert len(names) == len(set(names)), "a module has two rows"
    assert all(n.endswith(".py") for n in names)
    problems = table_problems(names, modules)
    assert not problems, "docs/architecture.md ## Modules:\n" + "\n".join(problems)


# --------------------------------------------------------------------------- the checks can fail


def test_checks_catch_what_they_should(tmp_path):
    doc = tmp_path / "a.md"
    (tmp_path / "b.md").write_text("# Title\n\n## Some section (issue 22)\n")
    text = ("See [b](b.md), [a section](b.md#some-section-issue-22) and [here](#top).\n"
            "[gone](missing.md) [bad anchor](b.md#nowhere) `[in code](nowhere.md)`\n"
            "```\n[fenced](nowhere.md)\n```\n# Top\n")
    bad = broken_links(doc, text)
    assert len(bad) == 2 and "missing.md" in bad[0] and "#nowhere" in bad[1], bad

    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "__init__.py").write_text('"""Only a docstring."""\n')
    (package / "a.py").write_text("x = 1\n")
    (package / "sub" / "__init__.py").write_text("from .b import y\n")
    (package / "sub" / "b.py").write_text("y = 2\n")
    modules = module_files(package)
    assert modules == {"a.py", "sub/__init__.py", "sub/b.py"}
    layout = "## Layout\n\n| path | what |\n|---|---|\n| `a.py`, `sub/b.py` | x |\n| `gone.py` | y |\n| `nodir/` | z |\n"
    problems = table_problems(table_names(layout, "## Layout"), modules, tmp_path, package)
    assert problems == ["module sub/__init__.py is not in the table",
                        "gone.py is in the table but not a module of the package",
                        "nodir/ is in the table but not a directory"], problems
    assert slug("## Limits on input (issue 22)") == "limits-on-input-issue-22"
    assert slug("### Call it from your node") == "call-it-from-your-node"
