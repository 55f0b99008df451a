"""Running LAMMPS input scripts: in-process through the lammps module (1 rank) or with
mpirun and the lmp binary (N ranks). Both run the very same script file."""
import os
import shutil
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def lmp_binary():
    exe = os.environ.get("GSPH_LMP", str(ROOT / "build" / "lmp"))
    if not Path(exe).exists():
        raise FileNotFoundError(f"lmp not found at {exe}: run tools/setup.sh")
    return exe


def mpi_env():
    env = dict(os.environ)
    env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1", OMPI_MCA_btl="self,vader",
               OMPI_MCA_btl_vader_single_copy_mechanism="none")
    return env


def git_state():
    """HEAD's short hash, flagged when src/ has uncommitted changes (benchmark provenance)."""
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                             text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "src"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
        return rev + (" + uncommitted changes in src/" if dirty else "")
    except OSError:
        return "unknown"


def fmt_load(la):
    """Load averages (1/5/15 min) as 0.7/0.8/0.8, as the benchmark reports print them."""
    return "/".join(f"{x:.1f}" for x in la)


class RunResult:
    def __init__(self, ok, wall_s, error, log):
        self.ok, self.wall_s, self.error, self.log = ok, wall_s, error, log


def run_script(script: Path, workdir: Path, np: int = 1, quiet: bool = True) -> RunResult:
    """Run `script` in `workdir`; an error inside LAMMPS is returned, not raised, because an
    unstable discretisation stopping the run is a result for the studies."""
    workdir = Path(workdir)
    t0 = time.perf_counter()
    if np <= 1 and os.environ.get("GSPH_USE_BINARY", "0") != "1":
        from lammps import lammps
        cwd = os.getcwd()
        os.chdir(workdir)
        args = ["-log", "log.lammps", "-nocite"] + (["-screen", "none"] if quiet else [])
        lmp = lammps(cmdargs=args)
        err = None
        try:
            lmp.file(str(Path(script).name))
        except Exception as exc:    # LAMMPS error: the run stopped
            err = str(exc)
        finally:
            lmp.close()
            os.chdir(cwd)
        log = (workdir / "log.lammps").read_text(errors="replace")
        return RunResult(err is None, time.perf_counter() - t0, err, log)
    cmd = [lmp_binary(), "-in", Path(script).name, "-log", "log.lammps", "-nocite"]
    if np > 1:
        cmd = [shutil.which("mpirun") or "mpirun", "-np", str(np), *cmd]
    proc = subprocess.run(cmd, cwd=workdir, env=mpi_env(), capture_output=True, text=True)
    wall = time.perf_counter() - t0
    log = (workdir / "log.lammps").read_text(errors="replace") if (workdir / "log.lammps").exists() else ""
    err = None
    if proc.returncode != 0:
        lines = [ln for ln in (proc.stdout + proc.stderr).splitlines() if "ERROR" in ln]
        err = lines[0] if lines else f"exit code {proc.returncode}"
    return RunResult(proc.returncode == 0, wall, err, log)


def loop_time(log: str):
    """(seconds, steps, atoms) of the last 'Loop time of' line of a LAMMPS log."""
    for line in reversed(log.splitlines()):
        if line.startswith("Loop time of"):
            parts = line.split()
            return float(parts[3]), int(parts[8]), int(parts[11])
    return None


def last_thermo_step(log: str):
    """Step of the last thermo line (for runs that stopped with an error: no 'Loop time')."""
    step, inside = 0, False
    for line in log.splitlines():
        parts = line.split()
        if parts[:1] == ["Step"]:
            inside = True
            continue
        if inside and parts and parts[0].isdigit():
            step = int(parts[0])
        elif inside and parts and not parts[0].isdigit():
            inside = False
    return step


def read_table(path: Path):
    """Rows of a `fix print` table (first line '# name ...')."""
    import numpy as np
    path = Path(path)
    if not path.exists():
        return [], np.zeros((0, 0))
    lines = path.read_text().splitlines()
    names = lines[0].lstrip("#").split()
    rows = []
    for ln in lines[1:]:
        if ln.startswith("#") or not ln.strip():
            continue
        try:
            vals = [float(v) for v in ln.split()]
        except ValueError:
            continue
        if len(vals) == len(names):
            rows.append(vals)
    return names, np.array(rows).reshape(-1, len(names))
