#!/usr/bin/env python3
"""Tests of bench/accuracy/study.py stability: the probe that tells which of the
accuracy-cost study's settings the watchdog stops.

    /usr/bin/python3 tests/accuracy/test_stability_probe.py TALUS   (exit status non-zero on a failure)

At the study's cpu scale (a 2 cm square column of 4 mm cells, paper-equivalent
contacts), dt = 0.15 sqrt(m_min / Kn) steps the slivers' dashpots too coarsely:
talus stops seed 1 as unstable within its first 0.05 s, while the reference
(0.035) runs those 0.01 s cleanly. The counts merged into a findings.toml
(once, whatever the number of merges) are what talus inspect then tells a
scene at the neighbouring setting.
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(REPO / "bench" / "accuracy"))
import study  # noqa: E402

TALUS = sys.argv[1] if len(sys.argv) > 1 else str(REPO / "build/openmp/app/talus")


class StabilityProbe(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = Path(tempfile.mkdtemp(prefix="talus_stability_probe_"))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.work, ignore_errors=True)

    def test_a_coarse_safety_factor_is_stopped_and_the_reference_is_not(self):
        stopped, message = study.probe_one(TALUS, "cpu", "safety_0.15", {"safety": 0.15}, 1, self.work, 0.05, 1)
        self.assertTrue(stopped, "safety 0.15 ran its probe without the watchdog stopping it")
        self.assertIn("went unstable", message)
        self.assertIn("Energy from nowhere", message)
        stopped, message = study.probe_one(TALUS, "cpu", "reference", {}, 1, self.work, 0.01, 1)
        self.assertFalse(stopped, message)

    def test_the_counts_merged_into_findings_reach_talus_inspect(self):
        findings = self.work / "findings.toml"
        shutil.copy(REPO / "bench/accuracy/cpu_scale/findings.toml", findings)
        stability = {"reference": {"probed": 3, "stopped": 0, "probe": 0.05},
                     "safety_0.07": {"probed": 3, "stopped": 1, "probe": 0.05}}
        study.merge_stability(findings, stability)
        study.merge_stability(findings, stability)  # a second merge replaces the first
        text = findings.read_text()
        self.assertEqual(text.count("stopped_seeds = 1"), 1, text)
        self.assertEqual(text.count("probed_seeds = 3"), 2, text)
        block = text[text.index('name = "safety_0.07"'):]
        self.assertTrue(block.startswith('name = "safety_0.07"\nprobed_seeds = 3\nstopped_seeds = 1\nprobe_duration = 0.05\n'),
                        block[:200])
        p = subprocess.run([TALUS, "inspect", str(REPO / "configs/paper/square_5cm.toml")], capture_output=True,
                           text=True, env=dict(os.environ, TALUS_ACCURACY_FINDINGS=str(findings), OMP_PROC_BIND="false"))
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("cheaper safety_factor 0.07: 2.53x fewer steps, unstable in the study: the watchdog stopped "
                      "1 of 3 seeds within 0.05 s", p.stdout)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
