"""The Monte Carlo tutorial (docs/tutorials/monte-carlo): the commands of its page, run as they are
written (with the built `sens`), print the comparison the page shows, and the second-order map is
the closer one."""

import json
import os
import pathlib
import shlex
import subprocess
import sys

SOURCE = pathlib.Path(os.environ["SENS_TEST_SOURCE_DIR"])
TUTORIAL = SOURCE / "docs" / "tutorials" / "monte-carlo"
SENS = os.environ["SENS_TEST_CLI"]


def block_after(page, marker):
    """The text of the fenced code block that follows the marker line."""
    at = page.index(marker)
    start = page.index("\n", page.index("```", at)) + 1
    return page[start:page.index("```", start)]


def commands(block):
    """The block's commands, backslash continuations joined, each split as a shell would."""
    return [shlex.split(line) for line in block.replace("\\\n", " ").splitlines() if line.strip()]


def test_the_page_commands_report_what_the_page_shows(tmp_path):
    page = (TUTORIAL / "README.md").read_text()
    printed = None
    for argv in commands(block_after(page, "<!-- test: run -->")):
        if argv[0] == "sens":
            subprocess.run([SENS] + argv[1:], cwd=tmp_path, check=True, stdout=subprocess.DEVNULL)
        elif argv[:2] == ["python3", "agreement.py"]:
            out = subprocess.run([sys.executable, str(TUTORIAL / "agreement.py")] + argv[2:], cwd=tmp_path,
                                 check=True, capture_output=True, text=True)
            printed = out.stdout
        else:
            raise AssertionError(f"the test does not know how to run {argv}")
    assert printed is not None
    print(printed)
    assert printed == block_after(page, "<!-- test: output -->")

    u = json.loads((tmp_path / "mc.json").read_text())
    assert u["monte_carlo"]["samples"] == 10000 and u["monte_carlo"]["failed"] == 0
    first, second = u["comparison"]["first_order"], u["comparison"]["second_order"]
    assert second["mean_whitened"] < 0.1 * first["mean_whitened"]
    assert second["covariance_whitened"] < 0.75 * first["covariance_whitened"]
    assert second["mean_whitened"] < 2 * (6 / 10000) ** 0.5  # within twice the sampling noise
