#!/usr/bin/python3
"""pvg's EM against scikit-learn's GaussianMixture on the same points.

    /usr/bin/python3 tests/train/peer_sklearn.py check PVG DEMOS   # the ctest (quality, asserted)
    /usr/bin/python3 tests/train/peer_sklearn.py time PVG DEMOS    # the same fits, timed (printed only)
    PVG_BENCH_DUMP=/tmp ./build/host-release/tests/train/bench_train --benchmark_filter=EmFit
    /usr/bin/python3 tests/train/peer_sklearn.py bench /tmp        # the benchmark's 20 000 points

Needs Debian's python3-sklearn for /usr/bin/python3 (tools/setup.sh installs it); without it
the check exits 77, which ctest reports as skipped.

`check`: per shelf of the bundled demonstrations (DEMOS) and E in 3, 5, 8, `pvg train
--gaussians E` (default restarts) on six demonstrations, against ten single-init
scikit-learn fits (random_state 0..9) on the same points, two demonstrations held out. The
points are rebuilt here as pvg builds them (rest trimmed to 5 mm, 100 samples evenly in
time, respaced evenly along the path, phase k/99) and checked against the log-likelihood pvg reports (1e-9 per point).

pvg maximises J = log L − ½ Σ tr(Λ Σ_e⁻¹), Λ = λ N/E (docs/training.md, "GMM"); scikit-learn
adds reg_covar to each covariance instead, so its optimum of the same basin sits slightly
elsewhere. To judge the search (initialisation and restarts) on one objective, each
scikit-learn fit is polished by pvg's own EM step (M-step Σ_e = (S_e + Λ)/N_e, same
tolerance) before it is scored. Asserted: pvg's J per point ≥ the best polished fit's − 0.01
nats, and pvg's held-out log-likelihood per point ≥ that of GaussianMixture(E, n_init=10)'s
model (scikit-learn's defaults) − 0.1. Printed next to them: the held-out figure of the best
polished fit, and of GaussianMixture(n_init=10) regularised as pvg is (matched_peer): that
one is an honest peer for generalisation but not asserted, since its optimum is another and,
held out on two demonstrations, lands tenths of a nat either side of pvg's. One BLAS thread.
"""
import glob
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

for _threads in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # before numpy: one thread
    os.environ.setdefault(_threads, "1")

try:
    import numpy as np
    from sklearn.mixture import GaussianMixture
except ImportError as e:  # not a failure: the machine lacks Debian's python3-sklearn
    print(f"SKIPPED: scikit-learn is not installed for {sys.executable} ({e}); "
          "install Debian's python3-sklearn (tools/setup.sh) to run this check")
    sys.exit(77)

STILL_RADIUS_M = 0.005   # pvg train's default --still-radius
SAMPLES = 100            # and --samples
LAMBDA = 1e-6            # EmOptions::kDefaultRegularisation (λ0)
RELATIVE = 1e-3          # EmOptions::kDefaultRelativeRegularisation (ρ)
TOLERANCE = 1e-5         # EmOptions::kDefaultTolerance
TRAIN_GAP = 0.01         # nats per point, the bar
HELD_OUT_GAP = 0.1
COUNTS = (3, 5, 8)
MIN_SOFT_COUNT = 1e-3    # gmm_em.cpp's kMinSoftCount
SKLEARN_FITS = 10


def read_demo(path):
    a = np.loadtxt(path, delimiter=",", skiprows=1)
    return a[:, 0], a[:, 1:4]


def trimmed(t, x, r=STILL_RADIUS_M):  # host/train/src/trim.cpp
    n = len(t)
    first = 0
    while first + 1 < n and np.sum((x[first + 1] - x[0]) ** 2) <= r * r:
        first += 1
    last = n - 1
    while last > first + 1 and np.sum((x[last - 1] - x[-1]) ** 2) <= r * r:
        last -= 1
    return t[first:last + 1], x[first:last + 1]


def phase_points(path):  # host/train/src/resample.cpp: in time, then respaced along the path (--phase arc)
    t, x = trimmed(*read_demo(path))
    k = np.arange(SAMPLES) / (SAMPLES - 1)
    at = t[0] + (t[-1] - t[0]) * k
    at[-1] = t[-1]
    p = np.column_stack([np.interp(at, t, x[:, d]) for d in range(3)])
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    at = along[-1] * k
    at[-1] = along[-1]
    return np.column_stack([k] + [np.interp(at, along, p[:, d]) for d in range(3)])


def log_weights(gmm, x):
    prior, mean, cov = gmm
    out = []
    for p, m, c in zip(prior, mean, cov):
        chol = np.linalg.cholesky(c)
        z = np.linalg.solve(chol, (x - m).T)
        out.append(np.log(p) - 2 * np.log(2 * np.pi) - np.log(np.diag(chol)).sum() - 0.5 * (z * z).sum(0))
    return np.array(out)


def log_likelihood(gmm, x):  # per point
    lw = log_weights(gmm, x)
    top = lw.max(0)
    return float(np.mean(top + np.log(np.exp(lw - top).sum(0))))


def floor(x):  # λ: λ0 + ρ (var s, v, v, v), v the mean variance of x, y, z (gmm_em.cpp, regularisation_of)
    var = np.var(x, axis=0)
    return LAMBDA + RELATIVE * np.array([var[0]] + [var[1:].mean()] * 3)


def penalised_log_weights(gmm, x):  # log π_e N(x; μ_e, Σ_e) − ½ tr(Λ Σ_e⁻¹)
    lam = np.diag(floor(x))
    return log_weights(gmm, x) - 0.5 * np.array([np.trace(lam @ np.linalg.inv(c)) for c in gmm[2]])[:, None]


def objective(gmm, x):  # pvg's J per point
    lw = penalised_log_weights(gmm, x)
    top = lw.max(0)
    return float(np.mean(top + np.log(np.exp(lw - top).sum(0))))


def matched_peer(x, e, seed):
    """GaussianMixture(n_init=SKLEARN_FITS) with pvg's floor as its regularisation.

    scikit-learn adds one reg_covar to every variance; pvg's floor is λ_s on the phase and
    λ_v on x, y, z. Fitted on the points with the phase scaled by c = sqrt(λ_v/λ_s), where
    the floor is λ_v on every axis, with reg_covar = λ_v, and mapped back (mean/c, Σ/c² in
    the phase), its model is regularised as pvg's (pvg adds Λ/N_e = λ (N/E)/N_e, equal for
    Gaussians of equal weight)."""
    lam = floor(x)
    c = np.sqrt(lam[1] / lam[0])
    scale = np.array([c, 1.0, 1.0, 1.0])
    sk = GaussianMixture(e, covariance_type="full", n_init=SKLEARN_FITS, reg_covar=lam[1],
                         random_state=seed).fit(x * scale)
    back = 1.0 / scale
    return (sk.weights_, sk.means_ * back, sk.covariances_ * np.outer(back, back)[None])


def polished(gmm, x, iterations=500):  # pvg's EM step from gmm until J converges; None if a Gaussian dies
    n, e = len(x), len(gmm[0])
    lam = np.diag(floor(x))
    previous = None
    for _ in range(iterations):
        j = objective(gmm, x) * n
        if previous is not None and abs(j - previous) <= TOLERANCE * abs(j):
            break
        previous = j
        lw = penalised_log_weights(gmm, x)
        r = np.exp(lw - lw.max(0))
        r /= r.sum(0)
        count = r.sum(1)
        if count.min() < MIN_SOFT_COUNT:  # as gmm_em.cpp: the fit is unusable
            return None
        mean = (r @ x) / count[:, None]
        cov = np.array([((x - mean[k]).T * r[k]) @ (x - mean[k]) for k in range(e)])
        gmm = (count / n, mean, cov / count[:, None, None] + lam)
    return gmm


def pvg_fit(pvg, files, gaussians, tmp, extra=()):
    out = os.path.join(tmp, "fit.json")
    args = [pvg, "train", *files, "-o", out, "--gaussians", str(gaussians), "--clusters", "1", "--no-progress", *extra]
    started = time.perf_counter()
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    seconds = time.perf_counter() - started
    guide = json.load(open(out))["guides"][0]["gaussians"]
    report = json.load(open(os.path.join(tmp, "fit.report.json")))["guides"][0]
    gmm = (np.array([g["prior"] for g in guide]), np.array([g["mean"] for g in guide]),
           np.array([g["covariance"] for g in guide]))
    return gmm, report["log_likelihood_per_point"], seconds


def cases(demos):
    for task in ("lower_shelf", "upper_shelf"):
        files = sorted(glob.glob(os.path.join(demos, task + "_*.csv")))
        if len(files) < 8:
            raise SystemExit(f"{demos}: expected 8 {task} demonstrations, found {len(files)}")
        train = np.vstack([phase_points(f) for f in files[:6]])
        held = np.vstack([phase_points(f) for f in files[6:8]])
        for e in COUNTS:
            yield task, e, files[:6], train, held


def check(pvg, demos):
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for task, e, files, x, y in cases(demos):
            gmm, reported, _ = pvg_fit(pvg, files, e, tmp)
            if abs(log_likelihood(gmm, x) - reported) > 1e-9:
                raise SystemExit(f"{task} E={e}: the points rebuilt here are not pvg's "
                                 f"(log-likelihood {log_likelihood(gmm, x):.9f} vs pvg's {reported:.9f} per point)")
            raw_fits, polished_fits = [], []
            for seed in range(SKLEARN_FITS):
                sk = GaussianMixture(e, covariance_type="full", random_state=seed).fit(x)
                raw_fits.append((sk.score(x), sk.score(y)))
                p = polished((sk.weights_, sk.means_, sk.covariances_), x)
                if p is not None:
                    polished_fits.append((objective(p, x), log_likelihood(p, y)))
            if not polished_fits:
                raise SystemExit(f"{task} E={e}: every scikit-learn fit lost a Gaussian under pvg's EM step")
            best = max(polished_fits)        # the best of the ten on pvg's objective
            best_raw = max(raw_fits)         # what GaussianMixture(n_init=10) keeps: the best on its own
            peer = matched_peer(x, e, 0)     # the same, regularised as pvg is
            peer_held = log_likelihood(peer, y)
            j, held = objective(gmm, x), log_likelihood(gmm, y)
            # The search: pvg's J against the best polished fit's. Generalisation: pvg's
            # held-out log-likelihood against the model GaussianMixture(n_init=10) gives
            # (scikit-learn's defaults, reg_covar 1e-6). Printed only: the same regularised as
            # pvg is (matched_peer), whose optimum is another one, and held out on two
            # demonstrations tenths of a nat apart either way (docs/training.md, "GMM").
            same = abs(j - best[0]) <= TRAIN_GAP
            ok_train = j >= best[0] - TRAIN_GAP
            ok_held = held >= best_raw[1] - HELD_OUT_GAP
            ok = ok_train and ok_held
            failures += 0 if ok else 1
            print(f"{'ok  ' if ok else 'FAIL'} {task} E={e}: J/point pvg {j:.4f} vs best of {len(polished_fits)} sklearn "
                  f"(polished) {best[0]:.4f} ({j - best[0]:+.4f}; bar -{TRAIN_GAP}) | held-out LL/point pvg {held:.3f} "
                  f"vs sklearn n_init={SKLEARN_FITS} {best_raw[1]:.3f} ({held - best_raw[1]:+.3f}; bar -{HELD_OUT_GAP}); "
                  f"with pvg's floor {peer_held:.3f} ({held - peer_held:+.3f}), the polished fit {best[1]:.3f}"
                  f"{'' if same else ' (another optimum)'}"
                  f" | LL/point on the training points pvg {log_likelihood(gmm, x):.4f}, sklearn {best_raw[0]:.4f}")
    print(f"{len(COUNTS) * 2 - failures} passed, {failures} failed")
    return 1 if failures else 0


def timing(pvg, demos, repeats=3):
    print("time of the same fits: `pvg train --gaussians E --threads 1` (whole process, default restarts) "
          f"vs GaussianMixture(E, n_init={SKLEARN_FITS}), one BLAS thread; the least of {repeats} runs each, "
          "as wall time and as CPU time (user + system; the fairer figure on a loaded machine)")
    with tempfile.TemporaryDirectory() as tmp:
        totals = {"pvg wall": 0.0, "pvg cpu": 0.0, "sk wall": 0.0, "sk cpu": 0.0}
        for task, e, files, x, _ in cases(demos):
            best = {k: float("inf") for k in totals}
            for _ in range(repeats):
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                _, _, seconds = pvg_fit(pvg, files, e, tmp, ["--threads", "1"])
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
                best["pvg wall"] = min(best["pvg wall"], seconds)
                best["pvg cpu"] = min(best["pvg cpu"], cpu)
                started, started_cpu = time.perf_counter(), time.process_time()
                GaussianMixture(e, covariance_type="full", n_init=SKLEARN_FITS, random_state=0).fit(x)
                best["sk wall"] = min(best["sk wall"], time.perf_counter() - started)
                best["sk cpu"] = min(best["sk cpu"], time.process_time() - started_cpu)
            for k in totals:
                totals[k] += best[k]
            print(f"  {task} E={e}: wall pvg {best['pvg wall'] * 1e3:6.1f} ms, sklearn {best['sk wall'] * 1e3:6.1f} ms "
                  f"({best['sk wall'] / best['pvg wall']:.1f}x); cpu pvg {best['pvg cpu'] * 1e3:6.1f} ms, "
                  f"sklearn {best['sk cpu'] * 1e3:6.1f} ms ({best['sk cpu'] / best['pvg cpu']:.1f}x)")
        print(f"  total wall: pvg {totals['pvg wall']:.2f} s, sklearn {totals['sk wall']:.2f} s: "
              f"pvg {totals['sk wall'] / totals['pvg wall']:.1f}x faster (target >= 3x)")
        print(f"  total cpu:  pvg {totals['pvg cpu']:.2f} s, sklearn {totals['sk cpu']:.2f} s: "
              f"pvg {totals['sk cpu'] / totals['pvg cpu']:.1f}x faster (target >= 3x)")
    return 0


def bench(folder):
    train = np.loadtxt(f"{folder}/em_train.csv", delimiter=",")
    held = np.loadtxt(f"{folder}/em_held_out.csv", delimiter=",")
    times = []
    for _ in range(5):
        started = time.perf_counter()
        gm = GaussianMixture(5, covariance_type="full", random_state=0).fit(train)
        times.append(time.perf_counter() - started)
    print(f"sklearn EM E=5: median {np.median(times) * 1e3:.1f} ms, {gm.n_iter_} iterations, "
          f"held-out LL {gm.score(held):.5f} per sample")
    started = time.perf_counter()
    bics = [GaussianMixture(e, covariance_type="full", random_state=0).fit(train).bic(train) for e in range(1, 17)]
    print(f"sklearn BIC sweep 1..16: {time.perf_counter() - started:.2f} s, minimum at {int(np.argmin(bics)) + 1}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] in ("check", "time"):
        sys.exit((check if sys.argv[1] == "check" else timing)(sys.argv[2], sys.argv[3]))
    if len(sys.argv) == 3 and sys.argv[1] == "bench":
        sys.exit(bench(sys.argv[2]))
    sys.exit(__doc__)
