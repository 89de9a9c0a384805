#!/usr/bin/python3
"""Reference timing for bench_fem_export: SciPy's shift-invert eigsh on Matrix Market K, M.

usage: scipy_eigsh.py K.mtx M.mtx NEV SIGMA
Prints one line: "<wall seconds> <cpu seconds> <lambda_1> ... <lambda_NEV>" (ascending). Only
eigsh is timed (it factorises K - sigma M itself, as our solver does).
"""
import sys
import time

import numpy as np
import scipy.io
import scipy.sparse.linalg as sla


def main():
    K = scipy.io.mmread(sys.argv[1]).tocsc()
    M = scipy.io.mmread(sys.argv[2]).tocsc()
    nev = int(sys.argv[3])
    sigma = float(sys.argv[4])
    t0, c0 = time.perf_counter(), time.process_time()
    vals = sla.eigsh(K, k=nev, M=M, sigma=sigma, which="LM", return_eigenvectors=False)
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    print(dt, dc, " ".join("%.17g" % v for v in np.sort(vals)))


if __name__ == "__main__":
    main()
