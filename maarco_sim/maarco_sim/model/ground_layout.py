"""How the ground contact is cut up (docs/terrain.md), shared by the compiled kernel
(batch_kernel) and its slow reference (ground_contact): the segments per drive, the table of the
sunk arc's integral and the shear states' rows of the vehicle's state. The kernel's cache is named
by a digest of this file (compiled.py): change a figure here and every kernel compiles afresh.
"""

SEGMENTS = 4  # per drive, along its axis
SHEAR_ROW = 19  # the state's rows: across-blade shear j (2 x SEGMENTS), along-blade z (2 x SEGMENTS), belly (2)
ALONG_ROW = SHEAR_ROW + 2 * SEGMENTS
BELLY_ROW = ALONG_ROW + 2 * SEGMENTS
GROUND_ROWS = 4 * SEGMENTS + 2
ARC_POINTS = 65  # the sunk arc's integral tabulated at these sinkages delta / R, evenly from 0 ...
ARC_SINKAGE_MAX = 4.0  # ... to this (a drum buried two diameters deep); linear beyond
ARC_QUADRATURE = 64  # Gauss-Legendre nodes that compute each point of the table
MAX_LEADS = 8  # an ice sheet's leads (circles) the kernel's row holds
MAX_HEIGHTS = 1024  # a height map's samples the kernel's row holds (32 x 32, or 64 x 16, ...)
MAX_REGIONS = 4  # a ground's regions of other materials the kernel's row holds ...
MAX_REGION_VERTICES = 8  # ... each a polygon of at most this many vertices
