#!/usr/bin/python3
"""scikit-learn on the EM benchmark's own points, for a like-for-like comparison.

    PVG_BENCH_DUMP=/tmp ./build/host-release/tests/train/bench_train --benchmark_filter=EmFit
    /usr/bin/python3 tests/train/peer_sklearn.py /tmp     # needs Debian's python3-sklearn

Prints scikit-learn's time and held-out log-likelihood per sample for one fit with E = 5
(its defaults: k-means init, tol 1e-3, reg_covar 1e-6) and for the BIC sweep 1..16,
one fit each, as REFERENCE-FIGURES.md measured them.
"""
import sys
import time

import numpy as np
from sklearn.mixture import GaussianMixture

folder = sys.argv[1] if len(sys.argv) > 1 else "/tmp"
train = np.loadtxt(f"{folder}/em_train.csv", delimiter=",")
held = np.loadtxt(f"{folder}/em_held_out.csv", delimiter=",")

times = []
for _ in range(5):
    t0 = time.perf_counter()
    gm = GaussianMixture(5, covariance_type="full", random_state=0).fit(train)
    times.append(time.perf_counter() - t0)
print(f"sklearn EM E=5: median {np.median(times) * 1e3:.1f} ms, {gm.n_iter_} iterations, "
      f"held-out LL {gm.score(held):.5f} per sample")

t0 = time.perf_counter()
bics = [GaussianMixture(e, covariance_type="full", random_state=0).fit(train).bic(train) for e in range(1, 17)]
print(f"sklearn BIC sweep 1..16: {time.perf_counter() - t0:.2f} s, minimum at {int(np.argmin(bics)) + 1}")
