"""The README's synopsis is every command's usage line as the parser gives it, so it cannot drift."""

import re
from pathlib import Path

from maarco_bringup_scripts.cli import synopsis

README = Path(__file__).resolve().parents[2] / "README.md"


def test_the_readme_synopsis_is_the_parsers() -> None:
    found = re.search(r"<!-- synopsis -->\n```text\n(.*?)```\n<!-- /synopsis -->", README.read_text(), re.DOTALL)
    assert found is not None, "README.md has no <!-- synopsis --> block"
    assert found.group(1) == synopsis(), (
        "regenerate it: python -c 'from maarco_bringup_scripts.cli import synopsis; print(synopsis())'"
    )
