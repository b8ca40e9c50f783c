"""jointd-tune COMMAND: describe, run (local workers), worker, submit (Slurm), status, report."""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

from . import outputs, slurm, study as studies
from .space import SpecError, describe
from .spec import Spec, default_jointd, load

PACKAGE_PARENT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _spec(args, check_motions: bool = False) -> Spec:
    spec = load(args.spec, args.jointd, args.plugin_dir or None)
    spec.includes = [os.path.abspath(f) for f in getattr(args, "include", [])]
    spec.resolve_params(describe(spec.jointd, spec.plugin_dirs))
    if check_motions:  # once by run and submit, not by every worker they start
        spec.check_motions()
    return spec


def _dirs(args, spec: Spec) -> tuple[str, str]:
    study_dir = os.path.abspath(args.dir or os.path.join("studies", spec.name))
    return study_dir, os.path.abspath(args.runs_dir or study_dir)


def _worker_command(args, spec: Spec, study_dir: str, runs_dir: str, url: str) -> list[str]:
    command = [sys.executable, "-m", "jointd_tune", "worker", os.path.abspath(args.spec),
               "--dir", study_dir, "--runs-dir", runs_dir, "--storage", url,
               "--jointd", spec.jointd]
    for d in spec.plugin_dirs:
        command += ["--plugin-dir", d]
    for f in spec.includes:
        command += ["--include", f]
    return command


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = PACKAGE_PARENT + (os.pathsep + env["PYTHONPATH"]
                                          if env.get("PYTHONPATH") else "")
    return env


def cmd_describe(args) -> int:
    print(subprocess.run([args.jointd or default_jointd(), "--describe"]
                         + [a for d in args.plugin_dir for a in ("--plugin-dir", d)],
                         check=True, capture_output=True, text=True).stdout, end="")
    return 0


def cmd_worker(args) -> int:
    spec = _spec(args)
    study_dir, runs_dir = _dirs(args, spec)
    url = studies.storage_url(spec, study_dir, args.storage)
    ran = studies.worker(spec, study_dir, runs_dir, url, args.index)
    print(f"jointd-tune worker {args.index}: {ran} trials")
    return 0


def cmd_run(args) -> int:
    spec = _spec(args, check_motions=True)
    study_dir, runs_dir = _dirs(args, spec)
    url = studies.storage_url(spec, study_dir, args.storage)
    study = studies.open_study(spec, url)
    studies.prepare(spec, study)
    studies.baseline(spec, study, study_dir)  # once here, not in every worker
    logs = os.path.join(study_dir, "workers")
    os.makedirs(logs, exist_ok=True)
    start = time.monotonic()
    processes = []
    for index in range(args.workers):
        log = open(os.path.join(logs, f"worker-{index}.log"), "w")
        command = _worker_command(args, spec, study_dir, runs_dir, url) + ["--index", str(index)]
        processes.append((subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                           env=_env()), log))
    failed = []
    for index, (process, log) in enumerate(processes):
        if process.wait() != 0:
            failed.append((index, process.returncode))
        log.close()
    wall = time.monotonic() - start
    for index, code in failed:
        with open(os.path.join(logs, f"worker-{index}.log")) as f:
            how = f"killed by signal {-code}" if code < 0 else f"exited {code}"
            print(f"jointd-tune: worker {index} {how}:\n{f.read()[-2000:]}", file=sys.stderr)
    study = studies.open_study(spec, url)
    print(f"jointd-tune run {spec.name}: {args.workers} workers, {wall:.1f} s wall; "
          + outputs.write_all(spec, study, study_dir, plots=not args.no_plots))
    for line in outputs.recovery(spec, study):
        print(f"jointd-tune: {line}", file=sys.stderr)
    broken = [f"trial {t.number}: {t.user_attrs['failed']}" for t in outputs.results(study)
              if "failed" in t.user_attrs]
    if args.strict and broken:
        print("jointd-tune: failed runs:\n  " + "\n  ".join(broken), file=sys.stderr)
    # A worker that died has lost nothing as long as the others ran its trials.
    incomplete = outputs.unfinished(study)
    return 1 if incomplete or (args.strict and broken) else 0


def cmd_submit(args) -> int:
    spec = _spec(args, check_motions=True)
    study_dir, runs_dir = _dirs(args, spec)
    url = studies.storage_url(spec, study_dir, args.storage)
    studies.prepare(spec, studies.open_study(spec, url))
    tasks = args.tasks or int(spec.slurm.get("tasks", 2))
    os.makedirs(os.path.join(study_dir, "slurm"), exist_ok=True)
    script = os.path.join(study_dir, "slurm", "job.sh")
    with open(script, "w") as f:
        f.write(slurm.job_script(spec, _worker_command(args, spec, study_dir, runs_dir, url),
                                 study_dir, tasks))
    # The tasks find the package the way this process did.
    os.environ["PYTHONPATH"] = _env()["PYTHONPATH"]
    job = slurm.submit(script)
    with open(os.path.join(study_dir, "slurm", "jobs.txt"), "a") as f:
        f.write(job + "\n")
    print(f"jointd-tune submit {spec.name}: job {job}, {tasks} array tasks; {script}", flush=True)
    if not args.wait:
        return 0
    slurm.wait(job)
    study = studies.open_study(spec, url)
    print(outputs.write_all(spec, study, study_dir, plots=not args.no_plots))
    for line in outputs.recovery(spec, study):
        print(f"jointd-tune: {line}", file=sys.stderr)
    return 1 if outputs.unfinished(study) else 0


def cmd_status(args) -> int:
    spec = _spec(args)
    study_dir, _ = _dirs(args, spec)
    study = studies.open_study(spec, studies.storage_url(spec, study_dir, args.storage))
    best = outputs.best_trial(study)
    print(f"{spec.name}: {outputs.progress(study)}; {studies.summary_json(study)}"
          + (f"; best trial {best.number}: {best.value:.4f}" if best else "; no feasible trial"))
    for line in outputs.recovery(spec, study):
        print(f"  {line}")
    jobs_file = os.path.join(study_dir, "slurm", "jobs.txt")
    if os.path.exists(jobs_file):
        with open(jobs_file) as f:
            print(slurm.job_states(f.read().split()))
    return 0


def cmd_report(args) -> int:
    spec = _spec(args)
    study_dir, _ = _dirs(args, spec)
    study = studies.open_study(spec, studies.storage_url(spec, study_dir, args.storage))
    print(outputs.write_all(spec, study, study_dir, plots=not args.no_plots))
    return 0


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="jointd-tune", description=__doc__)
    commands = top.add_subparsers(dest="command", required=True)

    def common(p, spec=True):
        if spec:
            p.add_argument("spec", help="the study's YAML spec")
            p.add_argument("--dir", help="the study's folder (default studies/NAME)")
            p.add_argument("--runs-dir", help="where trial runs go (default the study's folder)")
            p.add_argument("--storage", help="journal:PATH or an RDB URL (default "
                           "journal:DIR/journal.log)")
            p.add_argument("--no-plots", action="store_true", help="skip the plots")
            p.add_argument("--include", action="append", default=[],
                           help="a config included after every motion's, e.g. "
                           "config/hal/mujoco.yaml (another engine)")
        p.add_argument("--jointd", help="the jointd binary (default $JOINTD, PATH, the build)")
        p.add_argument("--plugin-dir", action="append", default=[],
                       help="search controller plugins here first")
        return p

    common(commands.add_parser("describe", help="the plugins' parameters as JSON"),
           spec=False).set_defaults(run=cmd_describe)
    run = common(commands.add_parser("run", help="run a study with local worker processes"))
    run.add_argument("--workers", type=int, default=1)
    run.add_argument("--strict", action="store_true",
                     help="exit 1 when a run failed (a fall is a result, not a failure)")
    run.set_defaults(run=cmd_run)
    work = common(commands.add_parser("worker", help="one worker (what run and submit start)"))
    work.add_argument("--index", type=int, default=0,
                      help="its sampler's seed is the spec's + this")
    work.set_defaults(run=cmd_worker)
    sub = common(commands.add_parser("submit", help="submit the study as a Slurm job array"))
    sub.add_argument("--tasks", type=int, help="array tasks (default the spec's slurm.tasks, 2)")
    sub.add_argument("--wait", action="store_true", help="return when the array has ended")
    sub.set_defaults(run=cmd_submit)
    common(commands.add_parser("status", help="trials so far, best, Slurm jobs")).set_defaults(
        run=cmd_status)
    common(commands.add_parser("report", help="write trials.csv, best.yaml, plots, summary.md")
           ).set_defaults(run=cmd_report)
    return top


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.run(args)
    except SpecError as e:
        print(f"jointd-tune: {e}", file=sys.stderr)
        return 2
