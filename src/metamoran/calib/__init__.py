"""Rig calibration: camera intrinsics and radar-camera extrinsics (paper Sec. 8).

``camera``      :func:`calibrate_camera` from checkerboard photos (OpenCV), ``camera.json``
``extrinsics``  :func:`calibrate_extrinsics` from corner reflectors seen by radar and
                camera (whitened pixel residuals, RANSAC), ``PAIRS.json`` and
                ``extrinsics.json``

The radar's own channel calibration (TI's procedure) is
:mod:`metamoran.radar.calibration`. The submodules are imported on use: OpenCV is not
loaded by ``import metamoran.calib``.
"""
