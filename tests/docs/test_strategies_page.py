"""docs/strategies.md names every registered strategy, in the registry's order, with its twin."""
import re
from pathlib import Path

from entromap.explore.registry import STRATEGIES

PAGE = Path(__file__).resolve().parents[2] / "docs" / "strategies.md"


def test_the_page_lists_the_registry_in_its_order_and_every_twin():
    text = PAGE.read_text()
    block = text.split("this order (`entromap mission --help`):")[1].split("```text")[1].split("```")[0]
    assert [n.strip() for n in block.replace("\n", " ").split(",")] == list(STRATEGIES)
    twins = dict(re.findall(r"^\| `([a-z-]+)` \| `([a-z-]+)`", text, flags=re.M))
    coordinated = [n for n in STRATEGIES if f"{n}-uncoordinated" in STRATEGIES]
    assert all(twins.get(n) == f"{n}-uncoordinated" for n in coordinated)
