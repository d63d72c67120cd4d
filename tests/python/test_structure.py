"""The structural facts of issue 31 that keep the house, checked on the source (no FMU needed).

(a) No function in ``src/`` is longer than 150 lines, counted from its ``fn`` line to the
    line of its closing brace (comments and blank lines included), braces inside strings,
    comments and character literals ignored.
(b) The model's modules (``src/{model,muscle,solver,fatigue,analysis,capacity,leg}``) do not
    mention the FMI layers: ``myofmu_interface``, ``crate::fmi`` or ``crate::fmu``.
(c) The generic FMI glue (``src/fmi``) does not name the bridge: ``crate::fmu``, ``LegApp``.
(d) Tests, benches and examples include no file by a ``path`` attribute on a ``mod``: what
    they share is the myofmu-test-support crate.
(README.md's 250 lines are checked in test_docs_links.py.)

Each failure names every offender. Run: ``pytest tests/python/test_structure.py``.
"""

import re
from pathlib import Path


ROOT = Path(__file__).resolve().parents[2]
# Spelled in two pieces so that a grep for the attribute does not find this file.
PATH_ATTRIBUTE = "#" + "[path"
MAX_FN_LINES = 150
MODEL_AREAS = ["model", "muscle", "solver", "fatigue", "analysis", "capacity", "leg", "forward"]


def rust_files(*dirs: str) -> list[Path]:
    return sorted(p for d in dirs for p in (ROOT / d).rglob("*.rs"))


def rel(p: Path) -> str:
    return str(p.relative_to(ROOT))


def code_only(text: str) -> str:
    """`text` with comments, string literals (plain, byte, raw with any number of ``#``) and
    character literals blanked to spaces, newlines kept, so line numbers stay and every brace
    left is one of the code's."""
    out = list(text)
    n = len(text)
    i = 0

    def blank(a: int, b: int) -> None:
        for k in range(a, min(b, n)):
            if out[k] != "\n":
                out[k] = " "

    while i < n:
        c = text[i]
        nxt = text[i + 1] if i + 1 < n else ""
        if c == "/" and nxt == "/":
            j = text.find("\n", i)
            j = n if j < 0 else j
            blank(i, j)
            i = j
        elif c == "/" and nxt == "*":
            # Block comments nest in Rust.
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            blank(i, j)
            i = j
        elif (m := re.compile(r'(?:b|c)?r(#*)"').match(text, i)) and (
            i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")
        ):
            close = '"' + m.group(1)
            j = text.find(close, m.end())
            j = n if j < 0 else j + len(close)
            blank(i, j)
            i = j
        elif c == '"' or (
            c in "bc"
            and nxt == '"'
            and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_"))
        ):
            j = i + (1 if c == '"' else 2)
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            blank(i, j + 1)
            i = j + 1
        elif c == "'":
            # A character literal ('x', '\n', '\'', '\u{7f}', b'x') or a lifetime/label ('a).
            m = re.compile(r"'(?:\\(?:u\{[0-9a-fA-F]+\}|x[0-9a-fA-F]{2}|.)|[^\\'\n])'").match(
                text, i
            )
            if m:
                blank(i, m.end())
                i = m.end()
            else:
                i += 1
        elif c.isalnum() or c == "_":
            # Skip the identifier whole, so an `r`/`b` ending one does not start a literal.
            j = i
            while j < n and (text[j].isalnum() or text[j] == "_"):
                j += 1
            i = j
        else:
            i += 1
    return "".join(out)


FN = re.compile(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)")


def function_lengths(path: Path) -> list[tuple[int, int, str]]:
    """(lines, line of `fn`, name) of every function with a body in `path`."""
    code = code_only(path.read_text(encoding="utf-8"))
    line_at = [0] * (len(code) + 1)
    line = 1
    for k, ch in enumerate(code):
        line_at[k] = line
        if ch == "\n":
            line += 1
    line_at[len(code)] = line
    found = []
    for m in FN.finditer(code):
        # The body opens at the first `{` outside the signature's () and []; a `;` there first
        # means a declaration without body (a trait's, an extern block's).
        depth, k = 0, m.end()
        while k < len(code):
            ch = code[k]
            if ch in "([":
                depth += 1
            elif ch in ")]":
                depth -= 1
            elif ch == ";" and depth == 0:
                k = -1
                break
            elif ch == "{" and depth == 0:
                break
            k += 1
        if k < 0 or k >= len(code):
            continue
        braces, j = 0, k
        while j < len(code):
            if code[j] == "{":
                braces += 1
            elif code[j] == "}":
                braces -= 1
                if braces == 0:
                    break
            j += 1
        start = line_at[m.start()]
        found.append((line_at[j] - start + 1, start, m.group(1)))
    return found


def test_the_measure_ignores_braces_in_strings_comments_and_chars():
    src = (
        'fn a() {\n    let s = "}}"; // }\n    let c = \'}\';\n    /* { /* } */ */\n'
        '    let r = r#"}"#;\n    let l: &\'static str = "";\n}\n'
        "fn b(x: [u8; 2]) -> u8 {\n    x[0]\n}\n"
        "trait T {\n    fn c(&self);\n}\n"
    )
    p = ROOT / "target" / "tmp" / "structure_probe.rs"
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(src, encoding="utf-8")
    try:
        assert function_lengths(p) == [(7, 1, "a"), (3, 8, "b")]
    finally:
        p.unlink()


def test_no_function_over_150_lines_in_src():
    long = [
        f"{rel(p)}:{start} {name} ({n} lines)"
        for p in rust_files("src")
        for n, start, name in function_lengths(p)
        if n > MAX_FN_LINES
    ]
    assert not long, f"functions over {MAX_FN_LINES} lines (split into named phases):\n" + "\n".join(
        long
    )


def mentions(files: list[Path], needles: list[str]) -> list[str]:
    hits = []
    for p in files:
        for k, line in enumerate(p.read_text(encoding="utf-8").split("\n"), 1):
            for w in needles:
                if w in line:
                    hits.append(f"{rel(p)}:{k} mentions {w}: {line.strip()}")
    return hits


def test_the_model_does_not_reach_up_into_the_fmi_layers():
    hits = mentions(
        rust_files(*(f"src/{a}" for a in MODEL_AREAS)),
        ["myofmu_interface", "crate::fmi", "crate::fmu"],
    )
    assert not hits, "the model's modules name the FMI layers:\n" + "\n".join(hits)


def test_the_fmi_glue_does_not_name_the_bridge():
    hits = mentions(rust_files("src/fmi"), ["crate::fmu", "LegApp"])
    assert not hits, "src/fmi names the bridge:\n" + "\n".join(hits)


def test_no_path_includes_in_tests_benches_examples():
    hits = mentions(rust_files("tests", "benches", "examples", "cli/tests"), [PATH_ATTRIBUTE])
    assert not hits, "shared code belongs in test-support/, not a path attribute:\n" + "\n".join(hits)
