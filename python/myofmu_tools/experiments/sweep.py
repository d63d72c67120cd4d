"""Sweeps: many runs of the FMU over subjects and pedal designs, one Dask task per run.

    .venv/bin/myofmu-sweep --out out/sweep.parquet                 # this machine
    .venv/bin/myofmu-sweep --out out/sweep.parquet --scheduler tcp://host:8786

A run is the clutch pedal of the earlier main job pressed ``presses`` times by one subject:
the pedal's contact point moves along its path (a minimum-jerk press, a hold, a release, a
rest; ``myofmu_tools.pedal.clutch_motion``), the driver presses the spring's force at that travel
along the pedal's travel direction (``foot_load = 1``: the leg chooses the rest of its foot
force by the criterion), the pelvis sits on the seat with the thigh on a cushion, and the leg
finds its posture (``motion_input = 1``). The default FMU (the right leg) runs each subject's
model data through its ``model`` parameter: ``myofmu scale`` of the generic model by stature
(every segment by stature / 1.8 m) and whole-body mass.

The grid is the product of the lists given (``--statures``, ``--masses`` or ``--bmi``,
``--pedal-x``, ``--stiffness``, ``--criteria``, ``--fatigue-models``); ``--sample N`` draws N of its cases
instead (``--seed``). One row per run in the Parquet file: the case, then

* ``peak_demand``: the largest fraction of the leg's maximal normal force the pedal asked
  for (``pad.demand``); ``peak_activation`` and the muscle that reached it;
* ``peak_hip_force``, ``peak_knee_force``, ``peak_ankle_force``: the largest joint reaction
  (N, magnitude);
* ``min_fatigue_end``, ``mean_fatigue_end``: what fatigue left of the muscles' strength at the
  end (1 fresh; ``fatigue_model`` 0 leaves 1);
* ``max_contact_error`` (m) and ``out_of_reach_steps``: whether the subject reached the pedal;
* ``peak_reserve`` (N m): what the muscles could not give; ``model_hash``: the data that ran.

On Dask distributed (a ``LocalCluster`` of ``--workers`` processes by default, or the
scheduler of ``--scheduler``): a worker plugin sends the FMU to every worker once, which
extracts it once; each task takes its subject's model text and writes it once per worker; a
task lost with its worker is run again (``retries``). Progress is printed as runs finish.
"""
from __future__ import annotations

import argparse
import dataclasses
import hashlib
import itertools
import math
import os
import subprocess
import sys
import tempfile
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from distributed import WorkerPlugin

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.paths import DEFAULT_FMU, ROOT

GENERIC_MODEL = ROOT / "data" / "gait2392_r.json"
GENERIC_STATURE = 1.8   # m: the subject of the generic gait2392 model (myofmu scale --stature)
JOINTS = ("hip_r", "knee_r", "ankle_r")
PLUGIN = "myofmu-fmu"


@dataclass(frozen=True)
class Case:
    """One run: the subject (stature, m; whole-body mass, kg), the pedal (x of its contact
    point at rest, m, in the seat's frame: forward of the hip; its spring, N/m), the
    criterion, the fatigue model, the presses and the communication step (s)."""

    stature: float = 1.8
    mass: float = 75.0
    pedal_x: float = 0.70
    stiffness: float = 600.0
    criterion: int = 2
    fatigue_model: int = 0
    presses: int = 1
    dt: float = 0.005

    def setup(self) -> cm.ClutchSetup:
        return cm.ClutchSetup(pedal_rest=(self.pedal_x, cm.ClutchSetup().pedal_rest[1]),
                              stiffness=self.stiffness, duration=0.6, hold=0.5, release=0.6)


REST = 0.3   # s after each release


def subject_model(stature: float, mass: float, exe: Path | None = None) -> str:
    """The model data of a subject (JSON text): ``myofmu scale --stature --mass`` of the
    generic right leg."""
    exe = exe or ROOT / "target" / "release" / "myofmu"
    if not exe.is_file():
        raise FileNotFoundError(f"{exe}: build it with `cargo build --release`")
    with tempfile.TemporaryDirectory(prefix="myofmu-subject-") as d:
        out = Path(d) / "subject.json"
        subprocess.run([str(exe), "scale", str(GENERIC_MODEL), "--stature", repr(stature),
                        "--mass", repr(mass), "--name", f"subject_{stature:.3f}m_{mass:.1f}kg",
                        "-o", str(out)], check=True, capture_output=True)
        return out.read_text()


def run_case(fmu, case: Case, model_file: str | None) -> dict:
    """One run through fmpy (``fmu``: the .fmu or the folder it is extracted in; ``model_file``
    the subject's data, None for the built-in model): the row of the Parquet file."""
    from myofmu_tools.fmu.runner import LegFMU

    setup = case.setup()
    s = case.stature / GENERIC_STATURE
    period = setup.duration + setup.hold + setup.release + REST
    n = int(round(case.presses * period / case.dt))
    direction = setup.direction
    integers = {"motion_input": 1, "foot_load": 1, "criterion": case.criterion,
                "fatigue_model": case.fatigue_model}
    reals = {k: s * v for k, v in cm.CONTACT_PARAMETERS.items()}
    reals["seat.max_force"] = cm.SEAT_MAX_FORCE
    reals.update({f"q.{c}": v for c, v in setup.pelvis(s).items()})
    reals.update({f"pad.normal.{a}": float(direction[k]) for k, a in enumerate("xyz")})

    def inputs(t: float) -> dict:
        u = t % period
        contact = cm.contact_at(setup, u) if u < setup.end_time else cm.contact_at(setup, 0.0)
        travel = setup.travel_at(u)[0] if u < setup.end_time else 0.0
        return {**contact, "pad.normal_force": setup.preload + setup.stiffness * travel}

    strings = {"model": model_file} if model_file else None
    with LegFMU(fmu, instance="sweep", integers=integers, parameters=reals,
                initial_inputs=inputs(0.0), strings=strings, quiet=True) as leg:
        muscles = [v[len("muscle."):-len(".activation")] for v in leg.vr
                   if v.startswith("muscle.") and v.endswith(".activation")]
        names = ["pad.demand", "contact.position_error"]
        names += [f"muscle.{m}.activation" for m in muscles]
        names += [f"reaction.{j}.force.{a}" for j in JOINTS for a in "xyz"]
        reserves = [v for v in leg.vr if v.startswith("reserve.")]
        names += reserves
        in_names = list(inputs(0.0))
        in_refs, out_refs = leg.refs(in_names), leg.refs(names)
        rows = np.zeros((n, len(names)))
        reach = 0
        reach_ref = leg.refs(["contact.out_of_reach"])
        for k in range(n):
            t = k * case.dt
            x = inputs(t)
            leg.fmu.setReal(in_refs, [x[m] for m in in_names])
            leg.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=case.dt)
            rows[k] = leg.fmu.getReal(out_refs)
            reach += int(leg.fmu.getBoolean(reach_ref)[0] != 0)
        fatigue = np.asarray(leg.get([f"muscle.{m}.fatigue" for m in muscles]))
        model_hash = leg.get_string(["model_hash"])[0]
        warnings = sum(leg.messages.values())
    col = {name: rows[:, j] for j, name in enumerate(names)}
    act = np.column_stack([col[f"muscle.{m}.activation"] for m in muscles])
    peak = np.unravel_index(int(np.argmax(act)), act.shape)
    row = dataclasses.asdict(case)
    row.update({
        "peak_demand": float(np.max(col["pad.demand"])),
        "peak_activation": float(act[peak]),
        "peak_activation_muscle": muscles[peak[1]],
        **{f"peak_{j[:-2]}_force": float(np.max(np.sqrt(sum(col[f"reaction.{j}.force.{a}"] ** 2
                                                            for a in "xyz"))))
           for j in JOINTS},
        "min_fatigue_end": float(fatigue.min()),
        "mean_fatigue_end": float(fatigue.mean()),
        "max_contact_error": float(np.max(col["contact.position_error"])),
        "out_of_reach_steps": reach,
        "peak_reserve": float(np.max(np.abs(np.column_stack([col[r] for r in reserves])))),
        "steps": n,
        "fmu_messages": warnings,
        "model_hash": model_hash,
    })
    return row


def grid(statures, masses, pedal_x, criteria, fatigue_models, presses=1, dt=0.005,
         stiffness=(600.0,)) -> list[Case]:
    """Every combination; ``masses`` pairs with ``statures`` one to one."""
    return [Case(stature=h, mass=m, pedal_x=x, stiffness=k, criterion=c,
                 fatigue_model=f, presses=presses, dt=dt)
            for (h, m), x, k, c, f in itertools.product(zip(statures, masses), pedal_x,
                                                        stiffness, criteria, fatigue_models)]


# --- on Dask ------------------------------------------------------------------------------

def _worker_fmu(worker) -> str:
    return worker.plugins[PLUGIN].folder


class FmuPlugin(WorkerPlugin):
    """Dask worker plugin: the FMU's bytes travel to every worker once, and each worker
    extracts them once into its local directory (a restarted worker does it again)."""

    name = PLUGIN

    def __init__(self, fmu_bytes: bytes):
        self.fmu_bytes = fmu_bytes
        self.folder = None

    def setup(self, worker):
        digest = hashlib.sha256(self.fmu_bytes).hexdigest()[:16]
        folder = Path(worker.local_directory) / f"myofmu-{digest}"
        if not (folder / "modelDescription.xml").is_file():
            tmp = folder.with_suffix(".part")
            tmp.mkdir(parents=True, exist_ok=True)
            with zipfile.ZipFile(_bytes_io(self.fmu_bytes)) as z:
                z.extractall(tmp)
            os.replace(tmp, folder)
        self.folder = str(folder)

    def teardown(self, worker):
        pass


def _bytes_io(b: bytes):
    import io
    return io.BytesIO(b)


def _task(case: Case, model_text: str | None) -> dict:
    """What a worker runs: its extracted FMU, the subject's data written once per worker."""
    from distributed import get_worker

    w = get_worker()
    fmu = _worker_fmu(w)
    model_file = None
    if model_text is not None:
        digest = hashlib.sha256(model_text.encode()).hexdigest()[:16]
        p = Path(w.local_directory) / f"subject-{digest}.json"
        if not p.is_file():
            tmp = p.with_suffix(f".{os.getpid()}.part")
            tmp.write_text(model_text)
            os.replace(tmp, p)
        model_file = str(p)
    return run_case(fmu, case, model_file)


def run_sweep(cases: list[Case], fmu=DEFAULT_FMU, scheduler: str | None = None,
              workers: int = 2, out: Path | None = None, progress=print, retries: int = 3,
              on_submitted=None, client=None) -> list[dict]:
    """Every case as one Dask task; rows in the order of ``cases``, written to ``out``
    (Parquet) when given. ``on_submitted(client, futures)`` is called once all are submitted
    (the tests kill a worker there)."""
    from distributed import Client, LocalCluster, as_completed

    models = {}
    for c in cases:
        key = (c.stature, c.mass)
        if key not in models:
            models[key] = subject_model(c.stature, c.mass)
    own = client is None
    cluster = None
    if own:
        if scheduler:
            client = Client(scheduler)
        else:
            _unshadow_package()
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
    try:
        client.register_plugin(FmuPlugin(Path(fmu).read_bytes()), name=PLUGIN)
        texts = {k: client.scatter(v, broadcast=True) for k, v in models.items()}
        futures = [client.submit(_task, c, texts[(c.stature, c.mass)], retries=retries,
                                 pure=False, key=f"run-{i}") for i, c in enumerate(cases)]
        if on_submitted is not None:
            on_submitted(client, futures)
        index = {f.key: i for i, f in enumerate(futures)}
        rows: list[dict | None] = [None] * len(cases)
        t0 = time.perf_counter()
        for done, f in enumerate(as_completed(futures), 1):
            rows[index[f.key]] = f.result()
            if progress is not None:
                el = time.perf_counter() - t0
                progress(f"  {done}/{len(cases)} runs, {el:.1f} s, {done / el:.2f} runs/s")
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
    if out is not None:
        write_parquet(rows, out)
    return rows


def run_serial(cases: list[Case], fmu=DEFAULT_FMU, out: Path | None = None,
               progress=print) -> list[dict]:
    """The same rows in this process, one run after the other (no Dask): the reference the
    tests hold a sweep to, and the baseline of its throughput."""
    rows = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="myofmu-sweep-") as d:
        files = {}
        for i, c in enumerate(cases, 1):
            key = (c.stature, c.mass)
            if key not in files:
                files[key] = Path(d) / f"subject-{len(files)}.json"
                files[key].write_text(subject_model(c.stature, c.mass))
            rows.append(run_case(fmu, c, str(files[key])))
            if progress is not None:
                el = time.perf_counter() - t0
                progress(f"  {i}/{len(cases)} runs, {el:.1f} s, {i / el:.2f} runs/s")
    if out is not None:
        write_parquet(rows, out)
    return rows


def _unshadow_package() -> None:
    """LocalCluster's workers are spawned with this process's sys.path. A Python FMU run in
    this process (the pythonfmu pedal) put its resources folder first, and that folder holds
    a partial copy of myofmu_tools: such folders go to the end, so the workers import the
    real package."""
    ours = Path(__file__).resolve().parents[1]   # myofmu_tools/, above experiments/

    def shadows(p: str) -> bool:
        pkg = Path(p or ".") / "myofmu_tools"
        return pkg.is_dir() and pkg.resolve() != ours

    sys.path.sort(key=shadows)


def write_parquet(rows: list[dict], out: Path) -> None:
    import pandas as pd

    Path(out).parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_parquet(out, index=False)


def plot_heatmap(parquet: Path, png: Path) -> None:
    """Peak demand (percent of the leg's maximal normal force) by stature and pedal distance.
    A cell where the demand exceeded what the leg could press (the pedal out of its reach:
    the foot off the pad, the maximal normal force 0) is grey; ``*`` marks a subject whose
    foot missed the pedal's path on some steps (a coordinate at its range) while it could
    still press."""
    import pandas as pd

    from myofmu_tools.plotting import pyplot, save

    df = pd.read_parquet(parquet)
    hs, xs = sorted(df.stature.unique()), sorted(df.pedal_x.unique())
    z = np.full((len(hs), len(xs)), np.nan)
    miss = np.zeros_like(z, dtype=bool)
    for _, r in df.iterrows():
        i, j = hs.index(r.stature), xs.index(r.pedal_x)
        z[i, j] = 100 * r.peak_demand
        miss[i, j] = r.out_of_reach_steps > 0
    beyond = ~(z <= 100.0)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 5))
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("0.8")
    im = ax.imshow(np.ma.masked_where(beyond, z), origin="lower", aspect="auto", cmap=cmap,
                   extent=(xs[0] - 0.5 * _step(xs), xs[-1] + 0.5 * _step(xs),
                           hs[0] - 0.5 * _step(hs), hs[-1] + 0.5 * _step(hs)))
    for i, h in enumerate(hs):
        for j, x in enumerate(xs):
            text = "out of\nreach" if beyond[i, j] else f"{z[i, j]:.0f}" + ("*" if miss[i, j] else "")
            ax.text(x, h, text, ha="center", va="center", fontsize=8,
                    color="k" if beyond[i, j] else "w")
    ax.set_xticks(xs)
    ax.set_yticks(hs)
    ax.set_xlabel("pedal distance: contact point at rest, forward of the hip (m)")
    ax.set_ylabel("stature (m)")
    ax.set_title("peak clutch demand, % of the largest normal force the leg can press\n"
                 "(* the foot missed the pedal's path on some steps: a joint at its range)")
    fig.colorbar(im, ax=ax, label="% of the leg's maximal normal force")
    save(fig, png)


def _step(v) -> float:
    return float(v[1] - v[0]) if len(v) > 1 else 0.1


def _floats(s: str) -> list[float]:
    return [float(x) for x in s.split(",") if x]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=str(DEFAULT_FMU), help="the FMU (default %(default)s)")
    ap.add_argument("--out", default=str(ROOT / "out" / "sweep.parquet"))
    ap.add_argument("--scheduler", help="tcp://host:port of a Dask scheduler (default: a "
                                        "LocalCluster on this machine)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2,
                    help="LocalCluster worker processes (default: the cores)")
    ap.add_argument("--statures", default="1.55,1.65,1.75,1.85,1.95", help="m, comma-separated")
    ap.add_argument("--masses", help="kg, one per stature (default: --bmi)")
    ap.add_argument("--bmi", type=float, default=24.0, help="mass = bmi * stature^2 (kg)")
    ap.add_argument("--pedal-x", default="0.55,0.59,0.63,0.67,0.71,0.75,0.79",
                    help="pedal contact point at rest, m forward of the hip")
    ap.add_argument("--stiffness", default="600", help="the pedal spring's N/m (preload 30 N)")
    ap.add_argument("--criteria", default="2")
    ap.add_argument("--fatigue-models", default="0")
    ap.add_argument("--presses", type=int, default=1)
    ap.add_argument("--dt", type=float, default=0.005)
    ap.add_argument("--sample", type=int, help="draw this many cases from the grid")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--plot", help="also draw the heat map of peak demand into this PNG")
    ap.add_argument("--serial", action="store_true",
                    help="run the cases one after the other in this process (no Dask)")
    a = ap.parse_args(argv)
    statures = _floats(a.statures)
    masses = _floats(a.masses) if a.masses else [round(a.bmi * h * h, 3) for h in statures]
    if len(masses) != len(statures):
        ap.error("--masses needs one mass per stature")
    cases = grid(statures, masses, _floats(a.pedal_x), [int(x) for x in _floats(a.criteria)],
                 [int(x) for x in _floats(a.fatigue_models)], a.presses, a.dt,
                 _floats(a.stiffness))
    if a.sample:
        rng = np.random.default_rng(a.seed)
        cases = [cases[i] for i in sorted(rng.choice(len(cases), size=min(a.sample, len(cases)),
                                                     replace=False))]
    where = ("this process, one run after the other" if a.serial else
             a.scheduler or f"a LocalCluster of {a.workers} workers")
    print(f"sweep: {len(cases)} runs on {where}", file=sys.stderr)
    t0 = time.perf_counter()
    say = lambda m: print(m, file=sys.stderr)  # noqa: E731
    if a.serial:
        rows = run_serial(cases, fmu=a.fmu, out=Path(a.out), progress=say)
    else:
        rows = run_sweep(cases, fmu=a.fmu, scheduler=a.scheduler, workers=a.workers,
                         out=Path(a.out), progress=say)
    el = time.perf_counter() - t0
    steps = sum(r["steps"] for r in rows)
    cores = 1 if a.serial else a.workers if not a.scheduler else math.nan
    print(f"wrote {a.out}: {len(rows)} runs, {steps} steps in {el:.1f} s: "
          f"{len(rows) / el:.2f} runs/s ({len(rows) / el / cores:.2f} runs/s per core), "
          f"{steps / el:.0f} steps/s")
    if a.plot:
        plot_heatmap(Path(a.out), Path(a.plot))
        print(f"wrote {a.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
