"""The README cannot rot: its Python snippets run, in order, in one namespace; the commands it lists
name modules and scripts that exist, and each docs file it shows is produced by a command it names."""
import importlib.util
import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
SLOW = "<!-- test:slow -->"
"""A marker line just before a Python block that only the slow suite runs (an optimal-gait solve)."""


def python_blocks():
    """(line number, code, slow) of every ```python block."""
    out, lines = [], README.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].strip() == "```python":
            start = i + 1
            j = start
            while lines[j].strip() != "```":
                j += 1
            slow = i > 0 and lines[i - 1].strip() == SLOW
            out.append((start + 1, "\n".join(lines[start:j]), slow))
            i = j
        i += 1
    return out


def commands():
    """Every command line of the ```bash blocks (comments stripped)."""
    found = []
    for block in re.findall(r"```bash\n(.*?)```", README, flags=re.S):
        for line in block.splitlines():
            line = line.split("  #")[0].strip()
            if line and not line.startswith("#"):
                found.append(line)
    return found


def _run_blocks(tmp_path, monkeypatch, include_slow):
    monkeypatch.chdir(tmp_path)  # snippets that save files write here
    namespace = {}
    ran = 0
    try:
        for line, code, slow in python_blocks():
            if slow and not include_slow:
                continue
            exec(compile(code, f"README.md:{line}", "exec"), namespace)  # noqa: S102
            ran += 1
    finally:
        for value in list(namespace.values()):  # envs the snippets made
            close = getattr(value, "close", None)
            if callable(close) and type(value).__module__.startswith(("gymnasium", "biped_envs")):
                close()
    return ran


def test_readme_python_snippets_run(tmp_path, monkeypatch):
    assert _run_blocks(tmp_path, monkeypatch, include_slow=False) >= 6


@pytest.mark.slow
def test_readme_python_snippets_run_including_the_slow_ones(tmp_path, monkeypatch):
    assert _run_blocks(tmp_path, monkeypatch, include_slow=True) == len(python_blocks())


def test_readme_commands_name_existing_modules_and_scripts():
    missing = []
    for line in commands():
        words = shlex.split(line)
        if words[:2] == ["python", "-m"] and words[2] != "pytest":
            if importlib.util.find_spec(words[2]) is None:
                missing.append(line)
        elif words[0] == "python" and words[1].endswith(".py") and not (ROOT / words[1]).is_file():
            missing.append(line)
    assert missing == []


def test_every_docs_file_the_readme_shows_is_made_by_a_command_it_names():
    """Each image or table under docs/ that the README links is written by a listed command given
    ``--out`` into that file's folder or one above it (the training pipeline writes a folder per run)."""
    shown = set(re.findall(r"\]\((docs/[^)]+)\)", README))
    assert shown, "the README shows no docs files"
    outs = {Path(shlex.split(c)[shlex.split(c).index("--out") + 1]) for c in commands() if "--out" in shlex.split(c)}
    orphans = sorted(p for p in shown if not any(out in (Path(p).parent, *Path(p).parents[1:-1]) for out in outs))
    assert orphans == []
    assert all((ROOT / p).is_file() for p in shown), [p for p in shown if not (ROOT / p).is_file()]
