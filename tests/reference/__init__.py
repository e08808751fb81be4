"""Reference implementations in plain numpy of the compiled kernels.

The package runs one compiled path; these whole-batch numpy versions (no Python loop
over scans, beams or segments) compute the same quantities by other means, and the
tests compare the kernels against them on random and edge-case inputs:

- :mod:`reference.segmentation`: the jump-distance segmentation of ``segment_scans``;
- :mod:`reference.segment_features`: the 14 segment features of ``SegmentFeatures``;
- :mod:`reference.polygon`: the region moments of the polygons of ``PlaceScanFeatures``;
- :mod:`reference.geometry`: batched per-group reductions and fits used by the above.
- :mod:`reference.libm`: the kernels' inlined ``hypot`` against libm's (``np.hypot``).
"""
