"""The commands of the Python side are the console entry points of pyproject.toml (issue 31,
point 8): each is installed in the venv, answers --help, and every command the README, the docs
and the shell scripts name is one of them (or a file that exists)."""
import contextlib
import importlib
import io
import re
import sys
import tomllib
from pathlib import Path

import pytest

from myofmu_tools.paths import ROOT

SCRIPTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]


def pages() -> list[Path]:
    return ([ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md")),
             *sorted((ROOT / "scripts").glob("*.sh")), ROOT / ".ci" / "run"])


def test_the_names_are_prefixed_and_not_the_rust_command():
    assert len(SCRIPTS) >= 20
    for name in SCRIPTS:
        assert name.startswith("myofmu-") and name != "myofmu", name


@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_the_entry_point_is_installed_and_answers_help(name):
    module, _, func = SCRIPTS[name].partition(":")
    main = getattr(importlib.import_module(module), func)
    assert callable(main)
    assert (Path(sys.executable).parent / name).is_file(), \
        f"{name} not installed in the venv: run scripts/setup.sh (pip install -e .)"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        try:
            rc = main(["--help"])
        except SystemExit as e:       # argparse's --help
            rc = e.code
    assert rc in (0, None), (name, rc)
    assert out.getvalue().strip(), name


def test_every_command_the_docs_name_exists():
    missing = []
    for page in pages():
        text = page.read_text()
        # a command: .venv/bin/myofmu-NAME, or myofmu-NAME first on a line (a code block)
        for m in re.finditer(r"(?:\.venv/bin/|^\s*)(myofmu-[a-z0-9-]*[a-z0-9])\b", text, re.M):
            if m.group(1) not in SCRIPTS:
                missing.append(f"{page.relative_to(ROOT)}: {m.group(1)}")
        for m in re.finditer(r"(?<![\w/.-])scripts/[\w.]+\b", text):
            if not (ROOT / m.group(0)).exists():
                missing.append(f"{page.relative_to(ROOT)}: {m.group(0)}")
    assert not missing, "\n".join(missing)
