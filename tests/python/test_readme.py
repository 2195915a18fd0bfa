"""README.md's commands, run as a user would, so that the README cannot drift from the code.

Every line of README.md's ```sh blocks is a command, and every ```python block a script. They run in
README order in one scratch folder that holds copies of records/, examples/ and docs/ (a user's clone
without earlier results), with target/release (built first) and this interpreter's folder first on
PATH, as the README's install block sets them up. Each must exit with 0 within TIMEOUT seconds, and
every out/… or fmu/… file its trailing comment names (`slosh run …   # → out/x.csv`) must appear.

A command that takes minutes, needs the network or is this test's own set-up is listed in SKIPPED by
its exact text (without the comment), with the reason; an entry whose command is no longer in the
README fails the test, so that the list cannot go stale.
"""

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
CARGO = os.environ.get("CARGO", "cargo")
# Seconds a command may take: the README promises seconds; this leaves room for a busy 2-core machine.
TIMEOUT = 300

SKIPPED = {
    "cargo build --release": "this test builds it in the repository first (a scratch folder has no Cargo.toml)",
    'export PATH="$PWD/target/release:$PATH"': "this test puts target/release first on PATH itself",
    "python3 -m venv .venv && .venv/bin/pip install -q -r tests/python/requirements.txt":
        "needs the network; .ci/run has made the environment this test runs in",
    "cargo run --release -- run": "the main job: the whole record, a minute or more",
    "bash .ci/run": "the CI script that runs this test",
}

# A trailing comment: whitespace, `#`, whitespace (no command of the README has a `#` of its own).
COMMENT = re.compile(r"\s+#\s")
PROMISED = re.compile(r"\b(?:out|fmu)/[\w.+/-]*\w")


def blocks():
    """(language, text) of every fenced block of README.md, in order."""
    found, language, lines = [], None, []
    for line in README.read_text(encoding="utf-8").splitlines():
        if language is None:
            if line.startswith("```") and len(line) > 3:
                language, lines = line[3:].strip(), []
        elif line.startswith("```"):
            found.append((language, "\n".join(lines)))
            language = None
        else:
            lines.append(line)
    return found


def steps():
    """What the README asks a user to run: ("sh", command, promised files) or ("python", script, [])."""
    found = []
    for language, text in blocks():
        if language == "python":
            found.append(("python", text, []))
        elif language == "sh":
            for line in text.splitlines():
                line = line.strip()
                if not line or line.startswith("#"):
                    continue
                command, *comment = COMMENT.split(line, maxsplit=1)
                found.append(("sh", command.strip(), PROMISED.findall(" ".join(comment))))
    return found


def label(step):
    return step[1] if step[0] == "sh" else "python block: " + step[1].splitlines()[0]


STEPS = steps()


def test_the_readme_has_commands_and_every_skipped_one_is_still_in_it():
    commands = [s[1] for s in STEPS if s[0] == "sh"]
    assert len(commands) >= 10, commands
    assert any(s[0] == "python" for s in STEPS)
    stale = [c for c in SKIPPED if c not in commands]
    assert not stale, f"SKIPPED lists commands README.md no longer has: {stale}"


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    """A user's folder: copies of records/, examples/ and docs/, no out/ or fmu/*.fmu yet; slosh built."""
    build = [CARGO, "build", "--release", "-q", "--bin", "slosh"]
    built = subprocess.run(build, cwd=ROOT, capture_output=True, text=True)
    assert built.returncode == 0, built.stderr
    folder = tmp_path_factory.mktemp("readme")
    for name in ["records", "examples", "docs"]:
        shutil.copytree(ROOT / name, folder / name)
    return folder


def environment():
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(ROOT / "target" / "release"), str(Path(sys.executable).parent), env["PATH"]])
    return env


@pytest.mark.parametrize("step", STEPS, ids=label)
def test_a_readme_command_works_as_written(step, scratch):
    kind, text, promised = step
    if kind == "sh" and text in SKIPPED:
        pytest.skip(SKIPPED[text])
    command = ["bash", "-c", text] if kind == "sh" else [sys.executable, "-c", text]
    start = time.time()
    result = subprocess.run(command, cwd=scratch, env=environment(), capture_output=True, text=True, timeout=TIMEOUT)
    assert result.returncode == 0, f"{text}\nexit {result.returncode}\n{result.stdout}\n{result.stderr}"
    for name in promised:
        path = scratch / name
        assert path.is_file(), f"{text}\npromised {name}, which is not there\n{result.stdout}\n{result.stderr}"
        assert path.stat().st_mtime >= start - 1, f"{text}\n{name} is older than the command"
