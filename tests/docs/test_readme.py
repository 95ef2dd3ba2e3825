"""The code examples of the READMEs run as written, so that they cannot rot.

Every ```sh block of README.md and python/README.md and every ```python block
of python/README.md is found by scanning the files (an example added later is
picked up without touching this test). The commands of one file run in order,
each with bash, in one temporary folder, so that a later example may use the
files of an earlier one. They run verbatim: `build/release/isusim`,
`build/release/python` and `examples/` resolve to the built tree and the
source's example studies through links in the temporary folder, and `isusim` / `python3` on PATH are the built command line
and Debian's /usr/bin/python3. A command fails the test when it exits with a
non-zero status. Only the commands of SKIPPED below are not run, each for the
reason given; an entry that no longer matches a command of the READMEs fails
the test too (the README changed: re-check the entry).
"""

import os
import re
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("ISUSIM_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BINARY = Path(os.environ.get("ISUSIM_BINARY", SOURCE / "build/release/isusim"))
PYTHON_PACKAGE = Path(os.environ.get("ISUSIM_PYTHON_DIR", BINARY.parent / "python"))

# Which fenced blocks run, per file: the info string of the fence.
DOCS = {"README.md": ("sh",), "python/README.md": ("sh", "python")}

# Commands that are not run: exact text (comment removed) -> why.
SKIPPED = {
    "bash scripts/test.sh": "runs this test suite itself (it would recurse)",
    "bash scripts/paper.sh": "installs packages and builds the tree; the study it then runs "
    "(`python3 -m isusim paper`) runs in python_paper_smoke",
    'cmake --install build/release --prefix "$HOME/.local/isusim"': "installs into the home folder; "
    "install_consumer installs into a temporary prefix and uses the installed tree",
    "PYTHONPATH=build/release/python /usr/bin/python3 -m isusim paper --out paper-out": "the paper "
    "study (10 to 20 s); python_paper_smoke runs this command and checks every file it writes",
    "bash scripts/web.sh": "serves the page until stopped; `bash scripts/web.sh test` (.ci/run) builds "
    "and tests it in a browser",
    "bash scripts/web.sh build": "installs packages and compiles the WebAssembly module (minutes); "
    "`bash scripts/web.sh test` (.ci/run) runs this build and tests its result in a browser",
}


# A command that installs software or opens a browser must be in SKIPPED: it is
# never run by this test, even when nobody listed it yet.
NOT_RUN_UNLISTED = re.compile(r"^(sudo|apt|apt-get|dpkg|pip3?|npm|xdg-open|sensible-browser|firefox|chromium)\b"
                              r"|^\S*python3? -m pip\b")


def fenced_blocks(path: Path, languages):
    """(first line number, language, text) of each fenced block of `languages`
    (CommonMark: a fence is three or more backticks, the info string holds none,
    the closing fence is at least as long)."""
    blocks, lang, start, body, fence_len = [], None, 0, [], 0
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if lang is None:
            opening = re.match(r"^\s*(`{3,})\s*([^`\s]*)[^`]*$", line)
            if opening:
                lang, start, body, fence_len = opening.group(2).lower(), n + 1, [], len(opening.group(1))
        elif re.match(r"^\s*(`{3,})\s*$", line) and len(line.strip()) >= fence_len:
            if lang in languages:
                blocks.append((start, lang, "\n".join(body)))
            lang = None
        else:
            body.append(line)
    assert lang is None, f"{path}: unclosed ``` block from line {start - 1}"
    return blocks


def strip_comment(line: str) -> str:
    """A shell line without its trailing comment (a # outside quotes, after a blank or at the start)."""
    quote = None
    for i, c in enumerate(line):
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c == "#" and (i == 0 or line[i - 1] in " \t"):
            return line[:i].rstrip()
    return line.rstrip()


def shell_commands(start: int, text: str):
    """(line number, command) of a sh block; a trailing backslash continues a line."""
    out, pending, first = [], "", start
    for n, line in enumerate(text.splitlines(), start):
        if not pending:
            first = n
        if line.rstrip().endswith("\\"):
            pending += line.rstrip()[:-1] + " "
            continue
        command = strip_comment(pending + line).strip()
        pending = ""
        if command:
            out.append((first, command))
    return out


def examples():
    """Every example of DOCS as (file, line, language, code), in file order."""
    found = []
    for name, languages in DOCS.items():
        for start, lang, text in fenced_blocks(SOURCE / name, languages):
            if lang == "sh":
                found += [(name, n, "sh", c) for n, c in shell_commands(start, text)]
            else:
                found.append((name, start, lang, text))
    return found


EXAMPLES = examples()


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    """One working folder per README, with build/release/{isusim,python} and a PATH
    that holds `isusim` and `python3`."""
    if not BINARY.exists():
        pytest.fail(f"{BINARY}: the built command line is needed (ISUSIM_BINARY)")
    bin_dir = tmp_path_factory.mktemp("bin")
    (bin_dir / "isusim").symlink_to(BINARY)
    (bin_dir / "python3").symlink_to("/usr/bin/python3")
    out = {}
    for name in DOCS:
        work = tmp_path_factory.mktemp(name.replace("/", "_").replace(".", "_"))
        (work / "build/release").mkdir(parents=True)
        (work / "build/release/isusim").symlink_to(BINARY)
        (work / "build/release/python").symlink_to(PYTHON_PACKAGE)
        (work / "examples").symlink_to(SOURCE / "examples")  # the example studies of the README
        out[name] = work
    env = dict(os.environ, PATH=f"{bin_dir}:{os.environ.get('PATH', '/usr/bin:/bin')}", MPLBACKEND="Agg",
               PYTHONPATH=str(PYTHON_PACKAGE), PYTHONDONTWRITEBYTECODE="1")
    return out, env


def test_the_readmes_have_examples():
    langs = {(name, lang) for name, _, lang, _ in EXAMPLES}
    assert {("README.md", "sh"), ("python/README.md", "python")} <= langs, langs
    assert sum(1 for e in EXAMPLES if e[0] == "README.md") >= 5


def test_every_skipped_command_is_still_in_a_readme():
    commands = {code for _, _, lang, code in EXAMPLES if lang == "sh"}
    stale = sorted(set(SKIPPED) - commands)
    assert not stale, f"SKIPPED names commands no README has any more (update the list): {stale}"


SH = [e for e in EXAMPLES if e[2] == "sh"]
PYTHON_FILES = sorted({e[0] for e in EXAMPLES if e[2] == "python"})

# Runs the python blocks given as (file:line, code) pairs in one namespace, in
# order, as a reader would; a failure names the block's file and line.
RUNNER = """
import json, sys, traceback
ns = {"__name__": "__main__"}
for where, code in json.load(open(sys.argv[1])):
    try:
        exec(compile(code, where, "exec"), ns)
    except BaseException:
        print(f"example {where} failed:", file=sys.stderr)
        traceback.print_exc()
        sys.exit(1)
"""


def _run(argv, cwd, env, what):
    p = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, (f"{what}: exit status {p.returncode}\n"
                               f"--- stdout\n{p.stdout[-3000:]}\n--- stderr\n{p.stderr[-3000:]}")


@pytest.mark.parametrize("name, line, lang, command", SH, ids=[f"{e[0]}:{e[1]}" for e in SH])
def test_shell_example_runs(name, line, lang, command, folders):
    work, env = folders
    if command in SKIPPED:
        pytest.skip(f"{name}:{line}: {command!r} is not run: {SKIPPED[command]}")
    assert not NOT_RUN_UNLISTED.search(command), (
        f"{name}:{line}: {command!r} installs or opens something: list it in SKIPPED of this test with the reason")
    _run(["bash", "-e", "-o", "pipefail", "-c", command], work[name], env, f"{name}:{line}: {command}")


@pytest.mark.parametrize("name", PYTHON_FILES)
def test_python_examples_run(name, folders):
    import json

    work, env = folders
    blocks = [(f"{n}:{line}", code) for n, line, lang, code in EXAMPLES if n == name and lang == "python"]
    state = work[name] / "python_examples.json"
    state.write_text(json.dumps(blocks))
    _run(["/usr/bin/python3", "-c", RUNNER, str(state)], work[name], env, f"{name}: python examples")


if __name__ == "__main__":  # lists what the test runs
    for e in EXAMPLES:
        print(f"{e[0]}:{e[1]} [{e[2]}] {e[3].splitlines()[0]}{'   (skipped)' if e[3] in SKIPPED else ''}")
