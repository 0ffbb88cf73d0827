"""sens.validate is `sens validate` as data: the same rows, statuses and differences."""

import pytest
from conftest import SEED_PERIOD, SEED_X0, cli_json, floats

import sens

TOF = 0.3 * SEED_PERIOD


def same_rows(report, cli):
    assert report.model == cli["model"] and report.order == cli["order"]
    assert report.reference == cli["reference"] and report.passed == cli["pass"]
    assert report.reference_note == cli["reference_note"]
    assert len(report.rows) == len(cli["backends"])
    for row, c in zip(report.rows, cli["backends"]):
        assert row["backend"] == c["backend"]
        assert row["status"] == c["status"].lower(), (row, c)
        assert row["pass"] == c["pass"] and row["exact"] == c["exact"]
        for k in ("order", "steps", "xf", "stm", "stt", "dxf_du", "compared"):
            assert row[k] == c.get(k, [] if k == "compared" and row["order"] is None else None), (k, row, c)
        assert row["beyond_tolerance"] == c.get("beyond_tolerance", [])
        assert row["message"] == c.get("message", "")
        assert row["lineage"] == c.get("lineage", "")


def test_all_backends_as_the_cli():
    report = sens.validate("two_body", "all", SEED_X0, TOF, order=2, tolerance=1e-10)
    cli = cli_json("validate", "--model", "two_body", "--backends", "all", "--order", "2", "--state", floats(SEED_X0),
                   "--tof", repr(TOF), "--tolerance", "1e-10")
    same_rows(report, cli)
    assert report.passed and report.reference == "variational"
    # The explicit variational equations against hyperdual's propagation: rounding, not identity.
    assert 0.0 < report["hyperdual"]["stt"] < 1e-14
    assert "reference" in report.table()


def test_a_list_with_routed_options_as_the_cli():
    report = sens.validate("orbit_raising", ["dual", "finite-difference", "hyperdual"], [1.0, 0.0, 0.0, 1.0], 2.0,
                           controls=[0.2], options={"finite-difference.stencil": 7, "mode": "pairs"})
    cli = cli_json("validate", "--model", "orbit_raising", "--backends", "dual,finite-difference,hyperdual",
                   "--state", "1,0,0,1", "--control", "0.2", "--tof", "2", "--option", "finite-difference.stencil=7",
                   "--option", "mode=pairs")
    same_rows(report, cli)
    assert report.reference == "dual"
    assert report["finite-difference"]["status"] == "approximation"
    assert report["dual"]["dxf_du"] == 0.0


def test_errors():
    with pytest.raises(ValueError, match="option 'colour'"):
        sens.validate("two_body", ["dual"], SEED_X0, TOF, options={"colour": "red"})
    with pytest.raises(ValueError, match="tolerance must be positive"):
        sens.validate("two_body", ["dual"], SEED_X0, TOF, tolerance=0)
    with pytest.raises(ValueError, match="backends is empty"):
        sens.validate("two_body", [], SEED_X0, TOF)
