"""numpy's PCA over time on the matrix bench_pca wrote: the peer of sunlapse's
streaming TemporalBasis. Reads X (N x T float32, stored as bench_pca's
tile-major blocks, each block column-major), then times exactly what the
importer does: G = X.T @ X, numpy.linalg.eigh(G), and the projection onto the
top K eigenvectors, B = X @ V[:, -K:]. Prints one JSON line.

    python3 bench/pca_numpy.py X.bin N T K TILE_ROWS
"""
import json
import resource
import sys
import time

import numpy as np


def main():
    path, n, t, k, tile_rows = sys.argv[1], *map(int, sys.argv[2:6])
    x = np.empty((n, t), dtype=np.float32)
    with open(path, "rb") as f:
        for begin in range(0, n, tile_rows):
            rows = min(tile_rows, n - begin)
            block = np.fromfile(f, dtype=np.float32, count=rows * t).reshape(t, rows)
            x[begin:begin + rows, :] = block.T
    start = time.perf_counter()
    g = x.T @ x
    gram_s = time.perf_counter() - start
    w, v = np.linalg.eigh(g.astype(np.float64))
    eig_s = time.perf_counter() - start - gram_s
    basis = x @ v[:, -k:].astype(np.float32)
    total_s = time.perf_counter() - start
    peak_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"seconds": total_s, "gram_seconds": gram_s, "eigh_seconds": eig_s,
                      "peak_rss_bytes": peak_kb * 1024, "top_eigenvalue": float(w[-1]),
                      "basis_checksum": float(np.abs(basis[:, -1]).sum()),
                      "numpy": np.__version__}))


if __name__ == "__main__":
    main()
