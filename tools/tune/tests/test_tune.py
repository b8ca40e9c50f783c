"""Tests of jointd-tune against a stand-in jointd (fake_jointd.py): specs, search spaces, the
trial function, local workers, grids, constraints, outputs and the Slurm job script."""
import csv
import os
import subprocess
import sys
import tempfile
import textwrap
import unittest

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from jointd_tune import outputs, slurm, study as studies  # noqa: E402
from jointd_tune.space import SpecError, build_param, describe  # noqa: E402
from jointd_tune.spec import load  # noqa: E402

FAKE = os.path.join(HERE, "fake_jointd.py")
TOOL = os.path.join(os.path.dirname(HERE), "jointd-tune")


class StudyFolder(unittest.TestCase):
    """A temporary folder with motion configs and a spec writer."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        for name, text in (("crouch-fam.yaml", "include: base-fam.yaml\n"),
                           ("crouch-off.yaml", "include: base.yaml\n")):
            with open(os.path.join(self.dir, name), "w") as f:
                f.write(text)

    def tearDown(self):
        self.tmp.cleanup()

    def spec(self, body: str, name="study.yaml"):
        path = os.path.join(self.dir, name)
        with open(path, "w") as f:
            f.write(textwrap.dedent(body))
        spec = load(path, FAKE, [])
        spec.resolve_params(describe(FAKE, []))
        return spec

    def tune(self, *args):
        return subprocess.run([sys.executable, TOOL, *args, "--jointd", FAKE],
                              capture_output=True, text=True, cwd=self.dir)


BASIC = """\
trials: 12
seed: 3
parameters:
  fam.alpha: {range: [0.05, 2.0], log: true}
motions:
  crouch: {config: crouch-fam.yaml, learning_off: crouch-off.yaml, duration_s: 20}
objective: {joints: [l_knee_pitch], no_worse_than_off: true}
pruning: {enabled: false}
"""


class SearchSpace(unittest.TestCase):
    def setUp(self):
        self.plugins = describe(FAKE, [])

    def test_declared_range_is_the_default(self):
        p = build_param("fam.alpha", {}, "learning", self.plugins, [])
        self.assertEqual((p.low, p.high, p.group), (0, 10, "learning"))

    def test_narrowing_outside_the_declaration_is_refused(self):
        with self.assertRaisesRegex(SpecError, r"inside the declared \[0, 10\]"):
            build_param("fam.alpha", {"range": [0, 20]}, "learning", self.plugins, [])

    def test_log_needs_a_positive_range(self):
        with self.assertRaisesRegex(SpecError, "log: true needs a range above 0"):
            build_param("fam.alpha", {"log": True}, "learning", self.plugins, [])

    def test_unknown_plugin_and_parameter_name_what_exists(self):
        with self.assertRaisesRegex(SpecError, "no plugin 'ilc' .loadable: fam"):
            build_param("ilc.learning_gain", {}, "learning", self.plugins, [])
        with self.assertRaisesRegex(SpecError, "declares no 'alfa'.*alpha"):
            build_param("fam.alfa", {}, "learning", self.plugins, [])

    def test_enum_choices_and_grid_values_are_checked(self):
        p = build_param("knees/fam.alpha_mode", {}, "learning", self.plugins, [])
        self.assertEqual((p.group, p.choices), ("knees", ["per_update", "per_cycle"]))
        with self.assertRaisesRegex(SpecError, "'per_tick' is not one of"):
            build_param("fam.alpha_mode", {"choices": ["per_tick"]}, "learning", self.plugins, [])
        with self.assertRaisesRegex(SpecError, "1.5 is not an integer"):
            build_param("fam.error_sets", {"values": [2, 1.5]}, "learning", self.plugins, [])

    def test_motion_parameter_takes_only_the_specs_motions(self):
        with self.assertRaisesRegex(SpecError, "a list of the spec's motions"):
            build_param("motion", {"values": ["walk"]}, "learning", self.plugins, ["crouch"])


class Specs(StudyFolder):
    def test_unknown_key_and_missing_config_are_named(self):
        with self.assertRaisesRegex(SpecError, r"unknown keys \['trails'\]"):
            self.spec(BASIC + "trails: 3\n")
        with self.assertRaisesRegex(SpecError, "motions.walk.config: no file"):
            self.spec(BASIC.replace("crouch: {config: crouch-fam.yaml", "walk: {config: x.yaml"))

    def test_a_key_given_twice_is_refused_with_its_line(self):
        twice = r"(?s)duplicate key 'seed' \(first at line 2\).*line 3"
        with self.assertRaisesRegex(SpecError, twice):
            self.spec(BASIC.replace("seed: 3\n", "seed: 3\nseed: 4\n"))
        with self.assertRaisesRegex(SpecError, "duplicate key 'log'"):
            self.spec(BASIC.replace("log: true}", "log: true, log: false}"))

    def test_constraint_needs_an_off_config(self):
        with self.assertRaisesRegex(SpecError, "have no learning_off: config"):
            self.spec(BASIC.replace(" learning_off: crouch-off.yaml,", ""))

    def test_run_dir_template_takes_parameter_names_with_dots(self):
        self.assertEqual(studies.run_dir_of("sweep/{fam.alpha}/{motion}-{trial:03d}", 7, "walk",
                                            {"fam.alpha": 0.05}), "sweep/0.05/walk-007")
        with self.assertRaisesRegex(KeyError, "no field {leak}"):
            studies.run_dir_of("{leak}", 0, "walk", {})


class LocalStudy(StudyFolder):
    def test_two_workers_run_every_trial_and_write_the_outputs(self):
        spec = self.spec(BASIC)
        done = self.tune("run", spec.path, "--workers", "2", "--dir", "out")
        self.assertEqual(done.returncode, 0, done.stderr + done.stdout)
        with open(os.path.join(self.dir, "out", "trials.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 12)
        self.assertEqual({r["state"] for r in rows}, {"COMPLETE"})
        best = min((r for r in rows if r["feasible"] == "True"), key=lambda r: float(r["score"]))
        with open(os.path.join(self.dir, "out", "best.yaml")) as f:
            best_yaml = yaml.safe_load(f)
        self.assertAlmostEqual(best_yaml["joints"]["settings"]["learning"]["fam"]["alpha"],
                               float(best["fam.alpha"]))
        self.assertLess(float(best["score"]), 0.4)  # TPE finds the valley near alpha 0.7
        for name in ("summary.md", "plots/history.png", "plots/slices.png",
                     "baseline/crouch/report.json"):
            self.assertTrue(os.path.exists(os.path.join(self.dir, "out", name)), name)
        with open(os.path.join(self.dir, "out", "summary.md")) as f:
            self.assertIn(f"Best: trial {best['trial']}", f.read())

    def test_falls_failures_and_constraint_breaks_are_results_not_crashes(self):
        spec = self.spec(BASIC.replace("trials: 12", "trials: 4").replace(
            "fam.alpha: {range: [0.05, 2.0], log: true}", "fam.alpha: {values: [0.7, 1.3, 1.5, 1.9]}")
            + "sampler: grid\n")
        done = self.tune("run", spec.path, "--dir", "out", "--no-plots")
        self.assertEqual(done.returncode, 0, done.stderr + done.stdout)
        with open(os.path.join(self.dir, "out", "trials.csv")) as f:
            rows = {float(r["fam.alpha"]): r for r in csv.DictReader(f)}
        self.assertEqual(sorted(rows), [0.7, 1.3, 1.5, 1.9])
        self.assertEqual(rows[1.9]["fell"], "True")
        self.assertEqual(float(rows[1.9]["score"]), 90.0)
        self.assertIn("jointd exited 2", rows[1.5]["failed"])
        self.assertEqual(rows[1.3]["crouch.worst_joint"], "l_hip_roll")  # 0.15 against 0.05 off
        self.assertEqual(rows[1.3]["feasible"], "False")
        self.assertEqual([r["feasible"] for a, r in sorted(rows.items())],
                         ["True", "False", "False", "False"])
        self.assertAlmostEqual(outputs.best_trial(studies.open_study(
            spec, studies.storage_url(spec, os.path.join(self.dir, "out")))).params["fam.alpha"],
            0.7)

    def test_a_grid_over_motions_runs_each_once_into_named_folders(self):
        spec = self.spec("""\
            sampler: grid
            parameters:
              motion: {}
              fam.alpha: {values: [0.1, 1]}
            motions:
              a: {config: crouch-fam.yaml, duration_s: 10}
              b: {config: crouch-off.yaml, duration_s: 10}
            objective: {joints: [l_knee_pitch]}
            run: {dir: "{motion}/{fam.alpha}", telemetry: true, telemetry_rate_hz: 10}
            """)
        done = self.tune("run", spec.path, "--workers", "2", "--dir", "study", "--runs-dir",
                         "results", "--no-plots")
        self.assertEqual(done.returncode, 0, done.stderr + done.stdout)
        runs = sorted(os.path.relpath(d, os.path.join(self.dir, "results")) for d, _, files in
                      os.walk(os.path.join(self.dir, "results")) if "report.json" in files)
        self.assertEqual(runs, ["a/0.1", "a/1", "b/0.1", "b/1"])
        with open(os.path.join(self.dir, "results", "b", "1", "config.yaml")) as f:
            config = yaml.safe_load(f)
        self.assertEqual(config["joints"]["settings"]["learning"]["fam"]["alpha"], 1.0)
        self.assertEqual(config["daemon"]["telemetry_rate_hz"], 10)
        self.assertTrue(config["include"].endswith("crouch-off.yaml"))
        self.assertTrue(os.path.exists(os.path.join(self.dir, "results", "a", "1",
                                                    "telemetry.csv")))

    def test_pruning_stops_a_clearly_bad_trial_after_its_first_motion(self):
        spec = self.spec(BASIC.replace("pruning: {enabled: false}", "pruning: {startup_trials: 3}")
                         .replace("fam.alpha: {range: [0.05, 2.0], log: true}",
                                  "fam.alpha: {values: [0.7, 0.6, 0.8, 0.75, 1.7]}")
                         .replace("duration_s: 20}", "duration_s: 20}\n  again: {config: "
                                  "crouch-fam.yaml, learning_off: crouch-off.yaml, duration_s: 20}")
                         + "sampler: grid\n")
        url = studies.storage_url(spec, os.path.join(self.dir, "s"))
        studies.worker(spec, os.path.join(self.dir, "s"), os.path.join(self.dir, "s"), url, 0)
        study = studies.open_study(spec, url)
        states = {t.params["fam.alpha"]: t.state.name for t in study.get_trials()}
        self.assertEqual(states[1.7], "PRUNED")
        self.assertEqual(states[0.7], "COMPLETE")
        pruned = [t for t in study.get_trials() if t.params["fam.alpha"] == 1.7][0]
        self.assertGreater(pruned.user_attrs["constraint"], 0)  # unproven, so not feasible
        self.assertNotIn("again.score", pruned.user_attrs)


class Summary(StudyFolder):
    GRID = BASIC.replace("fam.alpha: {range: [0.05, 2.0], log: true}",
                         "fam.alpha: {values: VALUES}") + "sampler: grid\n"

    def summary(self, values: str) -> str:
        spec = self.spec(self.GRID.replace("VALUES", values))
        done = self.tune("run", spec.path, "--dir", "out", "--no-plots")
        self.assertEqual(done.returncode, 0, done.stderr)
        with open(os.path.join(self.dir, "out", "summary.md")) as f:
            return f.read()

    def test_a_feasible_lowest_score_is_the_best_and_nothing_else(self):
        text = self.summary("[0.7, 0.9]")
        self.assertIn("Best: trial 0, score **0.1000°**", text)
        self.assertNotIn("Ignoring the constraint", text)
        self.assertNotIn("nearest to keeping it", text)
        self.assertIn("| crouch | 0.1000 | l_hip_roll | +0.000 |", text)

    def test_a_lower_infeasible_score_is_named_with_the_tables_measure(self):
        # 0.75: knee 0.15, hip roll 0.15 against 0.05 with learning off; 0.9: knee 0.3, hip 0.05.
        text = self.summary("[0.75, 0.9]")
        self.assertIn("Best: trial 1, score **0.3000°**", text)
        self.assertIn("Ignoring the constraint, the lowest score would be trial 0's 0.1500° "
                      "(worst: crouch l_hip_roll +0.100° on learning off).", text)
        self.assertNotIn("nearest to keeping it", text)
        self.assertIn("| crouch | 0.3000 | l_hip_roll | +0.000 |", text)

    def test_without_a_feasible_trial_it_names_the_lowest_and_the_nearest(self):
        text = self.summary("[0.75, 1.3]")
        self.assertIn("No trial kept the constraint. Ignoring it, the lowest score is trial 0's "
                      "0.1500° (worst: crouch l_hip_roll +0.100° on learning off); the trial "
                      "nearest to keeping it is 0 at 0.1500°", text)
        self.assertIn("No feasible trial yet.", text)


class Repeatable(StudyFolder):
    def test_one_worker_with_a_seed_repeats_the_study_trial_for_trial(self):
        spec = self.spec(BASIC.replace("trials: 12", "trials: 6"))
        params = []
        for folder in ("first", "second"):
            done = self.tune("run", spec.path, "--dir", folder, "--no-plots")
            self.assertEqual(done.returncode, 0, done.stderr)
            with open(os.path.join(self.dir, folder, "trials.csv")) as f:
                params.append([(r["fam.alpha"], r["score"]) for r in csv.DictReader(f)])
        self.assertEqual(len(params[0]), 6)
        self.assertEqual(params[0], params[1])


class Slurm(StudyFolder):
    def test_submit_writes_the_array_and_hands_it_to_sbatch(self):
        bin_dir = os.path.join(self.dir, "bin")
        os.makedirs(bin_dir)
        with open(os.path.join(bin_dir, "sbatch"), "w") as f:  # records its arguments
            f.write(f"#!/bin/sh\necho \"$@\" > {self.dir}/sbatch.args\necho 4711\n")
        os.chmod(os.path.join(bin_dir, "sbatch"), 0o755)
        spec = self.spec(BASIC)
        done = subprocess.run([sys.executable, TOOL, "submit", spec.path, "--dir", "s", "--tasks",
                               "3", "--jointd", FAKE], capture_output=True, text=True,
                              cwd=self.dir, env=dict(os.environ, PATH=bin_dir + ":" +
                                                     os.environ["PATH"]))
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("job 4711, 3 array tasks", done.stdout)
        with open(os.path.join(self.dir, "sbatch.args")) as f:
            self.assertEqual(f.read().split(), ["--parsable", os.path.join(self.dir, "s", "slurm",
                                                                           "job.sh")])
        with open(os.path.join(self.dir, "s", "slurm", "job.sh")) as f:
            script = f.read()
        self.assertIn("#SBATCH --array=0-2\n", script)
        self.assertIn("journal:" + os.path.join(self.dir, "s", "journal.log"), script)
        with open(os.path.join(self.dir, "s", "slurm", "jobs.txt")) as f:
            self.assertEqual(f.read(), "4711\n")
        status = self.tune("status", spec.path, "--dir", "s")
        self.assertEqual(status.returncode, 0, status.stderr)
        self.assertIn("no feasible trial", status.stdout)

    def test_job_script_is_an_array_of_workers_on_one_storage(self):
        spec = self.spec(BASIC + "slurm: {partition: debug, time: '00:10:00'}\n")
        text = slurm.job_script(spec, ["/usr/bin/python3", "-m", "jointd_tune", "worker", "s y"],
                                "/shared/study", 4)
        self.assertIn("#SBATCH --array=0-3\n", text)
        self.assertIn("#SBATCH --partition=debug\n", text)
        self.assertIn("#SBATCH --time=00:10:00\n", text)
        self.assertIn("#SBATCH --output=/shared/study/slurm/task-%A_%a.out", text)
        self.assertIn("worker 's y' --index \"$SLURM_ARRAY_TASK_ID\"\n", text)


if __name__ == "__main__":
    unittest.main()
