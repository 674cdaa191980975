"""The synopsis in docs/running.md is every command's usage line as the parser gives it, so it cannot
drift; the README links to it."""

import re
from pathlib import Path

from maarco_bringup_scripts.cli import synopsis

DOCS = Path(__file__).resolve().parents[2] / "docs" / "running.md"


def test_the_synopsis_is_the_parsers() -> None:
    found = re.search(r"<!-- synopsis -->\n```text\n(.*?)```\n<!-- /synopsis -->", DOCS.read_text(), re.DOTALL)
    assert found is not None, "docs/running.md has no <!-- synopsis --> block"
    assert found.group(1) == synopsis(), (
        "regenerate it: python -c 'from maarco_bringup_scripts.cli import synopsis; print(synopsis())'"
    )
