"""Throughput, parallel scaling, contact search, start-up and memory of the batch simulator.

The same measurements as ``fragility bench`` (implementation: fragility/bench/suite.py, one process
per measurement in fragility/bench/worker.py), runnable from a clone without installing:

    python benchmarks/batch_throughput.py [--quick] [--json] [--sizes 1,8,64,256,512]
                                          [--duration-s 0.02] [--threads 1,2] [--arch cpu|cuda]

The full run takes a few minutes on 2 cores (of which about a minute is the cold compile);
``--quick`` well under one with a warm Taichi cache. Machines may be shared: compare the figures
of one run with each other, not across runs.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fragility.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
