"""The Python examples of the README and the docs pages run as pasted (those that need
no training run)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _python_blocks(page: str, section: str) -> list[str]:
    text = (ROOT / page).read_text()
    start = text.index(f"\n## {section}\n")
    end = text.find("\n## ", start + 1)
    return re.findall(r"```python\n(.*?)```", text[start:end], re.S)


@pytest.mark.parametrize(
    "page, section, index",
    [
        ("README.md", "A short tour", 0),
        ("docs/envs.md", "Quick example", 0),
        ("docs/envs.md", "Quick example", 1),
        ("docs/envs.md", "Quick example", 3),
        ("docs/seeing-the-game.md", "In Python", 0),
        ("docs/academy.md", "Quick example", 0),
    ],
)
def test_block_runs_as_pasted(page, section, index, tmp_path, monkeypatch):
    pytest.importorskip("PIL")  # the snippet saves a GIF (the video extra)
    block = _python_blocks(page, section)[index]
    assert "..." not in block, "a placeholder where code should be"
    monkeypatch.chdir(tmp_path)  # the snippets write under runs/
    namespace: dict = {}
    # Each block runs in a fresh namespace: what it uses it imports itself, except the
    # page's own "import sos_soccer_env" at the top of the quick example.
    code = compile("import sos_soccer_env\n" + block, f"{page} {section} #{index}", "exec")
    exec(code, namespace)
    if page == "docs/seeing-the-game.md":
        for name in ("game.json.gz", "game.html", "game.gif", "still.gif"):
            assert (tmp_path / "runs" / name).stat().st_size > 0, name
        assert sorted(p.name for p in tmp_path.iterdir()) == ["runs"]  # nothing beside it


def test_every_relative_link_of_the_readme_and_the_docs_resolves():
    pages = [ROOT / "README.md", ROOT / "DEVELOPERS.md", *sorted((ROOT / "docs").glob("*.md"))]
    dead = []
    for page in pages:
        for target in re.findall(r"\]\(([^)#\s]+)", page.read_text()):
            if "://" not in target and not (page.parent / target).exists():
                dead.append(f"{page.relative_to(ROOT)} -> {target}")
    assert not dead


def test_the_readme_is_a_front_page():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 300
    assert "\n## The two commands\n" in text
    # The prerequisites come before the commands, and each command checks for Rust first.
    commands = [line for line in text.splitlines() if line.startswith("(command -v cargo")]
    assert len(commands) == 2 and text.index("1.87") < text.index(commands[0])
    assert (ROOT / ".ci" / "run").read_text().splitlines()[-1] == commands[1]
