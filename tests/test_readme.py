"""The README's Python examples run as pasted (those that need no training run)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _python_blocks(section: str) -> list[str]:
    text = README.read_text()
    start = text.index(f"\n## {section}\n")
    end = text.find("\n## ", start + 1)
    return re.findall(r"```python\n(.*?)```", text[start:end], re.S)


@pytest.mark.parametrize(
    "section, index",
    [("Quick example", 0), ("Quick example", 1), ("Quick example", 3), ("Seeing the game", 0)],
)
def test_readme_block_runs_as_pasted(section, index, tmp_path, monkeypatch):
    pytest.importorskip("PIL")  # the snippet saves a GIF (the video extra)
    block = _python_blocks(section)[index]
    assert "..." not in block, "a placeholder where code should be"
    monkeypatch.chdir(tmp_path)  # the snippets write game.json.gz, game.html, ...
    namespace: dict = {}
    # Each block runs in a fresh namespace: what it uses it imports itself, except the
    # README's own "import sos_soccer_env" at the top of the quick example.
    code = compile("import sos_soccer_env\n" + block, f"README {section} #{index}", "exec")
    exec(code, namespace)
    if section == "Seeing the game":
        for name in ("game.json.gz", "game.html", "game.gif", "still.gif"):
            assert (tmp_path / name).stat().st_size > 0, name
