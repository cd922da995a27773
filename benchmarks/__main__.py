"""Benchmarks of aeroflex, every figure a ratio or a count measured in this run on this machine.

``python -m benchmarks`` prints a table; ``--json`` prints one JSON object: the keys of `TARGETS`
(each with its target), ``targets_met``, ``machine`` and the details behind them (``--help`` lists
them all).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
import tracemalloc

import control
import numpy as np

from aeroflex import DEFAULT_ORDER, Model, preset
from aeroflex.analysis.flutter import flutter_boundary
from aeroflex.analysis.pk import pk_flutter
from aeroflex.analysis.spectrum import relative_mismatch
from aeroflex.analysis.sweep import abscissa_map
from aeroflex.certify.lyapunov import computed_certificate, least_K
from aeroflex.certify.paper import optimise
from aeroflex.design.robust import robust_flutter
from aeroflex.design.uncertainty import DEFAULT_UNCERTAINTY, uncertainty_from
from aeroflex.loads.discrete import gust_history, tuned_gust
from aeroflex.loads.turbulence import turbulence, turbulence_record
from aeroflex.spanwise import Section
from benchmarks.fem_peer import closed_loop_matrix, refine

TOLERANCE = 1e-8


def machine() -> dict:
    """Cores, BLAS and versions of this run."""
    try:
        blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        blas_name = f"{blas.get('name')} {blas.get('version', '')}".strip()
    except Exception:  # an older numpy without mode="dicts"
        blas_name = "unknown"
    return {
        "cores": os.cpu_count(),
        "blas": blas_name,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "control": control.__version__,
        "machine": platform.machine(),
    }


def best_of(func, repeats: int = 3) -> float:
    """Best wall time of `repeats` calls, s."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times)


def sweep_overhead(model: Model) -> dict:
    """100 × 100 (k1, k2) abscissa map against bare eigvals on the same prebuilt matrices."""
    c = model.parameters.controller
    k1 = np.linspace(0.0, 4 * c.k1, 100)[:, None]
    k2 = np.linspace(0.0, 4 * c.k2, 100)[None, :]
    prebuilt = model.state_matrix(k1=k1, k2=k2)
    bare = best_of(lambda: np.linalg.eigvals(prebuilt).real.max(axis=-1))
    ours = best_of(lambda: abscissa_map(model, k1=k1, k2=k2))
    assert np.array_equal(
        abscissa_map(model, k1=k1, k2=k2).abscissa, np.linalg.eigvals(prebuilt).real.max(axis=-1)
    )
    # The route without aeroflex: assemble, StateSpace, feedback, poles at every point (on a sample).
    sample = [(float(a), float(b)) for a in k1[::10, 0] for b in k2[0, ::5]]
    params = model.parameters

    def naive() -> None:
        for a, b in sample:
            m = Model.build(params.replace(k1=a, k2=b), model.order)
            control.feedback(m.plant(), m.feedback_gain()).poles().real.max()

    naive_per_point = best_of(naive, 1) / len(sample)
    return {
        "grid_points": 10_000,
        "bare_eigvals_s": bare,
        "aeroflex_s": ours,
        "sweep_overhead_ratio": ours / bare,
        "naive_per_point_s": naive_per_point,
        "naive_route_ratio": naive_per_point / (ours / 10_000),
    }


def spanwise_cost(model: Model) -> dict:
    """The paper's wing against the same wing tapered (EI, GJ, ρ, the coefficient law as tables with a
    kink at 40 % span) at the same order: an airspeed sweep of 1000 points on each, the cost per point,
    and the build."""
    params = model.parameters
    l, a = params.wing.l, params.aero
    y = [0.0, 0.4 * l, l]

    def table(value: float) -> Section:
        return Section(y, [value, 0.75 * value, 0.5 * value])

    tapered = params.replace(
        **{n: table(params.values()[n]) for n in ("EI", "GJ", "rho", "alpha_w", "alpha_phi")}
    )
    speeds = np.linspace(0.0, 2.0 * a.U_ref, 1000)
    uniform_s = best_of(lambda: abscissa_map(model, airspeed=speeds))
    tapered_model = Model.build(tapered, model.order)
    tapered_s = best_of(lambda: abscissa_map(tapered_model, airspeed=speeds))
    build_uniform = best_of(lambda: Model.build(params, model.order))
    build_tapered = best_of(lambda: Model.build(tapered, model.order))
    return {
        "spanwise_sweep_cost_ratio": tapered_s / uniform_s,
        "spanwise_build_s": build_tapered,
        "uniform_build_s": build_uniform,
        "spanwise_states": tapered_model.state_size,
    }


def flutter_cost(model: Model) -> dict:
    """Solves of the flutter finder at 1e-8 against a uniform scan reaching 1e-3."""
    top = 30.0 * model.parameters.aero.U_ref
    bnd = flutter_boundary(model, (0.0, top), closed_loop=False, rtol=TOLERANCE)
    step = 1e-3 * bnd.speed
    grid = np.arange(0.0, top + step, step)
    abscissa = abscissa_map(model, airspeed=grid, closed_loop=False).abscissa
    first = grid[np.argmax(abscissa > 0)]
    return {
        "flutter_speed": bnd.speed,
        "flutter_solves": bnd.solves,
        "scan_solves": int(grid.size),
        "scan_error": abs(first - bnd.speed) / bnd.speed,
    }


def _slow(a: np.ndarray, cutoff: float) -> np.ndarray:
    values = np.linalg.eigvals(a)
    return refine(a, values[values.real > cutoff])


def accuracy_per_dof() -> dict:
    """Unknowns each discretization needs for the closed-loop eigenvalues of `paper` right of −1/(2η)
    to 1e-8 relative. Both are solved the same way (in-vacuo modal energy coordinates, dense eigvals,
    then Rayleigh-quotient refinement of the slow eigenvalues)."""
    p = preset("paper")
    cutoff = -1.0 / (2 * p.wing.eta_w)
    reference = _slow(Model.build(p, 24).state_matrix(), cutoff)
    ours = next(
        n
        for n in range(2, 25)
        if relative_mismatch(reference, _slow(Model.build(p, n).state_matrix(), cutoff)) <= TOLERANCE
    )
    elements, errors = 4, {}
    while True:
        errors[elements] = relative_mismatch(reference, _slow(closed_loop_matrix(p, elements), cutoff))
        if errors[elements] <= TOLERANCE or elements > 400:
            break
        elements = int(math.ceil(elements * 1.25))
    fem_dofs = 4 * elements  # 2 per Hermite node and 2 per P2 element, less the root DOFs
    return {
        "aeroflex_order": ours,
        "aeroflex_dofs": 2 * ours,
        "fem_elements": elements,
        "fem_dofs": fem_dofs,
        "fem_error": errors[elements],
        "dof_ratio_vs_fem": fem_dofs / (2 * ours),
    }


def traced(func) -> tuple[float, int]:
    """Wall time (s) and peak traced memory (bytes) of one call."""
    tracemalloc.start()
    start = time.perf_counter()
    func()
    elapsed = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return elapsed, peak


def growth() -> dict:
    """Time and peak traced memory against the order N and against the sweep size."""
    p = preset("paper")
    by_order = []
    for n in (4, 8, 16, 32):
        elapsed, peak = traced(lambda n=n: np.linalg.eigvals(Model.build(p, n).state_matrix()))
        by_order.append({"order": n, "states": 4 * n, "seconds": elapsed, "peak_MiB": peak / 2**20})
    model = Model.build(p, DEFAULT_ORDER)
    by_grid = []
    for points in (100, 1_000, 10_000):
        k1 = np.linspace(0.0, 2e4, points)
        elapsed, peak = traced(lambda k1=k1: abscissa_map(model, k1=k1))
        by_grid.append({"points": points, "seconds": elapsed, "peak_MiB": peak / 2**20})
    return {
        "by_order": by_order,
        "by_grid": by_grid,
        "sweep_memory_ratio_1e4_vs_1e3": by_grid[2]["peak_MiB"] / by_grid[1]["peak_MiB"],
    }


def computed_certificate_cost(model: Model) -> dict:
    """Wall time of what ``certify --computed`` adds at the default order, and one SDP against N."""
    p = model.parameters
    K = optimise(p).K_E
    start = time.perf_counter()
    result = computed_certificate(model, K)
    elapsed = time.perf_counter() - start
    by_order = []
    for n in (2, 4, 6, 8):
        a = Model.build(p, n).state_matrix()
        seconds = best_of(lambda a=a: least_K(a, 0.9 * -2 * float(np.linalg.eigvals(a).real.max())), 1)
        by_order.append({"order": n, "states": 4 * n, "sdp_s": seconds})
    return {"computed_certificate_s": elapsed, "computed_order": result.order, "sdp_by_order": by_order}


def unsteady_cost() -> dict:
    """The Goland wing with Theodorsen loads: state-space flutter solves (lag states included), the p-k
    method's solves and iterations, their time ratio, and the sweep overhead on the larger state."""
    model = Model.build(preset("goland"), DEFAULT_ORDER)
    bnd = flutter_boundary(model, (0.0, 300.0), closed_loop=False, rtol=TOLERANCE)
    state_space_s = best_of(lambda: flutter_boundary(model, (0.0, 300.0), closed_loop=False, rtol=TOLERANCE))
    pk = pk_flutter(model, (0.0, 300.0))
    pk_s = best_of(lambda: pk_flutter(model, (0.0, 300.0)))
    k1 = np.linspace(0.0, 4e3, 100)[:, None]
    k2 = np.linspace(0.0, 4e3, 100)[None, :]
    prebuilt = model.state_matrix(k1=k1, k2=k2)
    bare = best_of(lambda: np.linalg.eigvals(prebuilt).real.max(axis=-1))
    ours = best_of(lambda: abscissa_map(model, k1=k1, k2=k2))
    return {
        "unsteady_states": model.state_size,
        "unsteady_flutter_speed": bnd.speed,
        "unsteady_flutter_solves": bnd.solves,
        "pk_flutter_speed": pk.speed,
        "pk_solves": pk.solves,
        "pk_iterations": pk.iterations,
        "pk_time_ratio": pk_s / state_space_s,
        "unsteady_sweep_overhead_ratio": ours / bare,
    }


def gust_cost() -> dict:
    """The Goland wing at 120 m/s: a tuned search over 20 gradients against one 1-cosine history on the
    same time grid; a turbulence Ā by Lyapunov against simulated records of 10 minutes that reach its RMS
    to 1 % (exactly sampled Dryden turbulence, records added until they do)."""
    model = Model.build(preset("goland"), DEFAULT_ORDER)
    tuned = tuned_gust(model, airspeed=120.0)
    times = tuned.history.times
    one_s = best_of(
        lambda: gust_history(
            model, "1-cos", airspeed=120.0, gradient=9.0, duration=times[-1], time_step=times[1]
        )
    )
    tuned_s = best_of(lambda: tuned_gust(model, airspeed=120.0))
    lyapunov_s = best_of(lambda: turbulence(model, airspeed=120.0, spectrum="dryden", psd=False))
    target = turbulence(model, airspeed=120.0, spectrum="dryden", psd=False).a_bar[0]
    records, error = 0, np.inf
    start = time.perf_counter()
    while error > 0.01 and records < 256:
        records = max(2 * records, 8)
        outputs = turbulence_record(
            model, airspeed=120.0, duration=600.0, time_step=0.02, records=records
        ).outputs
        error = abs(outputs[:, 0, 3000:].std() / target - 1)
    simulation_s = time.perf_counter() - start
    return {
        "tuned_gust_samples": times.size,
        "tuned_gust_cost_ratio": tuned_s / one_s,
        "turbulence_records": records,
        "turbulence_rms_error": error,
        "turbulence_cost_ratio": lyapunov_s / simulation_s,
    }


def robust_cost() -> dict:
    """2 000 flutter-speed samples of the Goland wing (EI, GJ, x_c within ±10 %, N = 4) in one process
    against a local Dask cluster of two single-threaded worker processes (started and warmed up before
    the clock runs): the parallel efficiency, and the eigenvalue solves per sample against the flutter
    finder's own count on the nominal wing."""
    import distributed

    params = preset("goland")
    uncertain = uncertainty_from(DEFAULT_UNCERTAINTY, params)
    options = dict(samples=2000, replicates=8, speed_range=(0.0, 300.0), closed_loop=False)
    model = Model.build(params, 4)
    start = time.perf_counter()
    serial = robust_flutter(model, uncertain, **options)
    serial_s = time.perf_counter() - start
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        executor = client.get_executor()
        robust_flutter(model, uncertain, executor=executor, chunk_size=4, **(options | {"samples": 16}))
        start = time.perf_counter()
        parallel = robust_flutter(model, uncertain, executor=executor, chunk_size=50, **options)
        parallel_s = time.perf_counter() - start
    nominal = flutter_boundary(Model.build(params, 4), (0.0, 300.0), closed_loop=False).solves
    return {
        "robust_samples": int(serial.open_loop_speed.size),
        "robust_serial_s": serial_s,
        "robust_dask_s": parallel_s,
        "robust_efficiency": serial_s / (2 * parallel_s),
        "robust_same_results": bool(np.array_equal(serial.open_loop_speed, parallel.open_loop_speed)),
        "robust_solves_per_sample": float(serial.solves.mean()),
        "robust_nominal_solves": nominal,
    }


def component_cost() -> dict:
    """One evaluation of the OpenMDAO flutter component (the p-k damping of four modes at seven airspeeds
    on the tapered wing, N = 3 per element) with its exact derivatives against 20 design values, over one
    without: the ratio of the times (best of three, each from a fresh input)."""
    import openmdao.api as om

    from aeroflex.openmdao import FlutterComponent
    from aeroflex.studies.optimization import wing

    params = wing()
    prob = om.Problem(reports=False)
    component = FlutterComponent(
        parameters=params,
        tables=("EI", "GJ", "rho", "I_w", "x_c"),
        airspeeds=np.linspace(57.5, 172.5, 7),
        order=3,
    )
    prob.model.add_subsystem("wing", component, promotes=["*"])
    prob.setup()
    values = params.wing.EI.values

    def evaluate(with_derivatives: bool):
        def run():
            prob.set_val("EI", values * (1 + 1e-3 * np.random.default_rng().random()))
            prob.run_model()
            if with_derivatives:
                prob.compute_totals(["damping", "damping_ks"], ["EI", "GJ", "rho", "I_w", "x_c"])

        return run

    plain, full = best_of(evaluate(False)), best_of(evaluate(True))
    return {
        "component_s": plain,
        "component_with_derivatives_s": full,
        "component_derivative_ratio": full / plain,
    }


def dlm_cost() -> dict:
    """The Goland wing at 1.02 kg/m³ under the doublet lattice, 8 × 16 panels per half at the default
    reduced frequencies: the matrices built cold (into an empty cache) and again from the cache, the p-k
    flutter solve on them, and the state space's flutter solve on their rational fit."""
    import os
    import tempfile

    from aeroflex.analysis.flutter import flutter_analysis
    from aeroflex.analysis.pk import dlm_aerodynamics, pk_flutter

    params = preset("goland").replace(
        air_density=1.02, aerodynamics="dlm", panels_chordwise=8, panels_spanwise=16
    )
    model = Model.build(params, 8)
    saved = os.environ.get("AEROFLEX_CACHE")
    with tempfile.TemporaryDirectory() as folder:
        os.environ["AEROFLEX_CACHE"] = folder
        try:
            start = time.perf_counter()
            aero = dlm_aerodynamics(model)
            cold = time.perf_counter() - start
            start = time.perf_counter()
            dlm_aerodynamics(model)
            cached = time.perf_counter() - start
            model.force_table()  # the state space's table, from the cache: its flutter solve is timed alone
        finally:
            if saved is None:
                os.environ.pop("AEROFLEX_CACHE")
            else:
                os.environ["AEROFLEX_CACHE"] = saved
    lattice_ks = int(np.count_nonzero(aero.reduced_frequencies <= aero.description["resolved_k"]))
    flutter = pk_flutter(aero, (0.0, 300.0))
    start = time.perf_counter()
    state_space = flutter_analysis(model, (0.0, 300.0))
    state_space_s = time.perf_counter() - start
    return {
        "dlm_panels": 2 * 8 * 16,
        "dlm_lattice_k": lattice_ks,
        "dlm_build_s_per_k": cold / lattice_ks,
        "dlm_cached_s": cached,
        "dlm_cache_ratio": cached / cold,
        "dlm_pk_solves": flutter.solves,
        "dlm_flutter_speed": flutter.speed,
        "dlm_state_space_flutter_solves": state_space.solves,
        "dlm_state_space_flutter_s": state_space_s,
        "dlm_state_space_flutter_speed": state_space.speed,
    }


TARGETS = {
    "sweep_overhead_ratio": ("<=", 1.3),
    "flutter_solves": ("<=", 40),
    "dof_ratio_vs_fem": (">=", 10.0),
    "computed_certificate_s": ("<=", 10.0),
    "unsteady_flutter_solves": ("<=", 40),
    "pk_solves": ("<=", 400),
    "unsteady_sweep_overhead_ratio": ("<=", 1.3),
    "tuned_gust_cost_ratio": ("<=", 3.0),
    "turbulence_cost_ratio": ("<=", 0.01),
    "robust_efficiency": (">=", 0.8),
    "dlm_cache_ratio": ("<=", 0.1),
    "spanwise_sweep_cost_ratio": ("<=", 1.2),
    "component_derivative_ratio": ("<=", 3.0),
}


DETAIL_KEYS = (
    "order",
    "component_s",
    "component_with_derivatives_s",
    "naive_route_ratio",
    "scan_solves",
    "growth",
    "pk_flutter_speed",
    "pk_iterations",
    "pk_time_ratio",
    "unsteady_flutter_speed",
    "unsteady_states",
    "tuned_gust_samples",
    "turbulence_records",
    "turbulence_rms_error",
    "robust_samples",
    "robust_serial_s",
    "robust_dask_s",
    "robust_same_results",
    "robust_solves_per_sample",
    "robust_nominal_solves",
    "spanwise_build_s",
    "uniform_build_s",
    "spanwise_states",
    "dlm_panels",
    "dlm_lattice_k",
    "dlm_build_s_per_k",
    "dlm_cached_s",
    "dlm_pk_solves",
    "dlm_flutter_speed",
    "dlm_state_space_flutter_solves",
    "dlm_state_space_flutter_s",
    "dlm_state_space_flutter_speed",
)
"""Keys of the JSON beside `TARGETS` that ``--help`` names (the figures behind the targets)."""


def main() -> None:
    targets = ", ".join(f"{key} {op} {bound:g}" for key, (op, bound) in TARGETS.items())
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks",
        description=f"Benchmarks of aeroflex, measured in this run on this machine. Keys with targets: {targets}. "
        f"Other keys: {', '.join(DETAIL_KEYS)}, targets_met, machine.",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    model = Model.build(preset("paper"), DEFAULT_ORDER)
    result = {"machine": machine(), "order": DEFAULT_ORDER}
    result |= sweep_overhead(model)
    result |= spanwise_cost(model)
    result |= flutter_cost(model)
    result |= accuracy_per_dof()
    result["growth"] = growth()
    result |= computed_certificate_cost(model)
    result |= unsteady_cost()
    result |= gust_cost()
    result |= robust_cost()
    result |= dlm_cost()
    result |= component_cost()
    result["targets_met"] = {
        key: (result[key] <= bound if op == "<=" else result[key] >= bound)
        for key, (op, bound) in TARGETS.items()
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    m = result["machine"]
    print(
        f"aeroflex benchmarks · {m['cores']} cores · BLAS {m['blas']} · numpy {m['numpy']} · "
        f"python-control {m['control']} · N = {DEFAULT_ORDER}"
    )
    rows = [
        (
            "sweep overhead (100x100 abscissa map / bare eigvals)",
            f"{result['sweep_overhead_ratio']:.3f}",
            "<= 1.3",
        ),
        ("naive python-control route / aeroflex, per point", f"{result['naive_route_ratio']:.0f}", ""),
        ("flutter solves to 1e-8", str(result["flutter_solves"]), "<= 40"),
        ("uniform scan solves to 1e-3", str(result["scan_solves"]), ""),
        (
            f"unknowns to 1e-8: FEM peer {result['fem_dofs']} / aeroflex {result['aeroflex_dofs']}",
            f"{result['dof_ratio_vs_fem']:.1f}",
            ">= 10",
        ),
        (
            f"certify --computed adds (front converged at N = {result['computed_order']}), s",
            f"{result['computed_certificate_s']:.2f}",
            "<= 10",
        ),
        (
            f"Goland, Theodorsen ({result['unsteady_states']} states): flutter solves to 1e-8",
            str(result["unsteady_flutter_solves"]),
            "<= 40",
        ),
        ("  p-k eigenvalue solves to 1e-6 (0 to 300 m/s)", str(result["pk_solves"]), "<= 400"),
        (
            f"  p-k: {result['pk_iterations']} iterations (root updates); time p-k / state space",
            f"{result['pk_time_ratio']:.2f}",
            "",
        ),
        ("  sweep overhead on the larger state", f"{result['unsteady_sweep_overhead_ratio']:.3f}", "<= 1.3"),
        (
            f"tuned gust, 20 gradients / one history ({result['tuned_gust_samples']} samples)",
            f"{result['tuned_gust_cost_ratio']:.2f}",
            "<= 3",
        ),
        (
            f"turbulence A_bar by Lyapunov / {result['turbulence_records']} records of 10 min "
            f"(RMS to {100 * result['turbulence_rms_error']:.2f} %)",
            f"{result['turbulence_cost_ratio']:.4f}",
            "<= 0.01",
        ),
        (
            f"robust flutter, {result['robust_samples']} samples: Dask 2 workers, parallel efficiency "
            f"({result['robust_serial_s']:.0f} s / 2 x {result['robust_dask_s']:.0f} s)",
            f"{result['robust_efficiency']:.2f}",
            ">= 0.8",
        ),
        (
            f"  solves per sample / the flutter finder's on the nominal wing ({result['robust_nominal_solves']})",
            f"{result['robust_solves_per_sample']:.1f}",
            "",
        ),
        (
            f"Goland DLM, {result['dlm_panels']} panels: matrices {result['dlm_build_s_per_k']:.2f} s per k, "
            f"p-k {result['dlm_pk_solves']} solves ({result['dlm_flutter_speed']:.2f} m/s); cached rerun / cold",
            f"{result['dlm_cache_ratio']:.3f}",
            "<= 0.1",
        ),
        (
            f"  state space on the rational fit: {result['dlm_state_space_flutter_solves']} solves, "
            f"{result['dlm_state_space_flutter_s']:.2f} s ({result['dlm_state_space_flutter_speed']:.2f} m/s)",
            "",
            "",
        ),
        (
            f"tapered wing (tables, {result['spanwise_states']} states) / uniform: airspeed sweep per point "
            f"(build {result['spanwise_build_s'] * 1e3:.1f} ms against {result['uniform_build_s'] * 1e3:.1f} ms)",
            f"{result['spanwise_sweep_cost_ratio']:.3f}",
            "<= 1.2",
        ),
        (
            f"OpenMDAO component with derivatives / without ({result['component_s']:.2f} s, tapered, 20 inputs)",
            f"{result['component_derivative_ratio']:.2f}",
            "<= 3",
        ),
        (
            "sweep peak memory, 10^4 / 10^3 points",
            f"{result['growth']['sweep_memory_ratio_1e4_vs_1e3']:.2f}",
            "flat",
        ),
    ]
    width = max(len(r[0]) for r in rows)
    for name, value, target in rows:
        print(f"{name:<{width}}  {value:>8}  {target}")
    for entry in result["growth"]["by_order"]:
        print(
            f"  order {entry['order']:>2} ({entry['states']:>3} states): {entry['seconds'] * 1e3:7.1f} ms, "
            f"{entry['peak_MiB']:6.2f} MiB peak"
        )
    for entry in result["growth"]["by_grid"]:
        print(
            f"  sweep {entry['points']:>6} points: {entry['seconds']:7.3f} s, {entry['peak_MiB']:6.2f} MiB peak"
        )
    for entry in result["sdp_by_order"]:
        print(
            f"  certificate SDP, order {entry['order']:>2} ({entry['states']:>3} states): {entry['sdp_s']:7.2f} s"
        )
    missed = [k for k, ok in result["targets_met"].items() if not ok]
    print("targets: all met" if not missed else f"targets missed: {', '.join(missed)}")


if __name__ == "__main__":
    main()
