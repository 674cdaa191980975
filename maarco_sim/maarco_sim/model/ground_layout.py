"""How the ground contact is cut up (docs/terrain.md), shared by the compiled kernel
(batch_kernel) and its slow reference (ground_contact): the segments per drive, the nodes of the
arc's quadrature and the shear states' rows of the vehicle's state. The kernel's cache is named
by a digest of this file (compiled.py): change a figure here and every kernel compiles afresh.
"""

import numpy as np

SEGMENTS = 4  # per drive, along its axis
SHEAR_ROW = 19  # the state's rows: across-blade shear j (2 x SEGMENTS), along-blade z (2 x SEGMENTS), belly (2)
ALONG_ROW = SHEAR_ROW + 2 * SEGMENTS
BELLY_ROW = ALONG_ROW + 2 * SEGMENTS
GROUND_ROWS = 4 * SEGMENTS + 2
ARC_NODES = 6  # Gauss-Legendre's, for the integral over the sunk arc, on [0, 1]
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(ARC_NODES)
ARC_NODES_01 = tuple(float(0.5 * (1.0 + t)) for t in _NODES)
ARC_WEIGHTS_01 = tuple(float(0.5 * w) for w in _WEIGHTS)
