"""Every verdict docs/results.md states, asserted with its threshold: a
regression (or an improvement that makes a 'not reproduced' claim pass)
fails here until the report is regenerated."""
import pytest

from eha_fmu import experiments as ex

CLAIMS = ex.claims()


@pytest.mark.parametrize("claim", CLAIMS, ids=[c.id for c in CLAIMS])
def test_published_verdict_holds(claim):
    numbers, verdict = claim.evaluate()
    assert verdict == claim.expected, f"{claim.id}: {numbers}"


def test_every_claim_not_reproduced_has_a_reason():
    for c in CLAIMS:
        if not c.expected:
            assert c.reason, c.id
