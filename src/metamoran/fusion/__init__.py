"""The Metamoran pipeline: camera-guided radar depth estimation and depth imaging.

Stages and modules (paper sections in brackets):

=====================  ===============================================================
``geometry``           pixel -> camera ray (distortion) -> radar frame; instance
                       azimuth spans; the mask row at radar elevation 0 per column
``contour``            S = M . P and the contour C (per azimuth the nearest surface,
                       mask interior only) with a robust reference depth and
                       outlier rejection [Sec. 5.1, Algorithm 1]
``template``           exact per-channel point-reflector model (Eq. 1), loop-averaged
                       elevation-0 channels, padded range spectra
``matched_filter``     P(d) over depth shifts: literal (synthesise + correlate) and fast
                       (back-projection, same d*), coherent and non-coherent [Sec. 5.1]
``heatmap``            gain-normalised range-azimuth beamforming (display, peak search)
``clutter``            CLEAN / successive cancellation on the raw I/Q with sub-bin
                       refinement and least-squares amplitudes [Sec. 5.2]
``weak``               per-class received-strength bounds vs distance, fitted and
                       shipped as ``data/weak_reflection_bounds.json`` [Sec. 5.3]
``occlusion``          occluder detection from masks; farther/closer peak rule [Sec. 7.1]
``concentration``      P(d) peaks whose return spreads past the object's span (a wall, a
                       cart beside it, a cancelled reflector's residue) set aside
                       before the peak choice [Sec. 5.2]
``size_prior``         depth floor / ceiling from class size and mask span (bounds the
                       search beside the monocular window) [Sec. 4]
``confidence``         P(the chosen depth is within 2 m): logistic model of the choice,
                       fitted on development captures, ``data/depth_confidence.json``
``imaging``            sparse peaks + shifted contour + per-azimuth-bin outlier
                       rejection = depth image; modified Hausdorff error [Sec. 6, Alg. 2]
``baselines``          naive fusion and monocular depth [Sec. 8]
``result``             result records and ``result.json`` (CAPTURE_FORMAT.md)
``figures``            heatmaps, P(d), depth images, labelled camera image
``pipeline``           ``run_pipeline(capture, *, options) -> PipelineResult``
``suite``              suite numbers against truth and lidar; bounds fitting
``moving``             Doppler detection of moving objects (hook of ``run_pipeline``),
                       one file per step, ``moving.figures`` [Sec. 5.3, 10.2]
``association``        moving detections matched to camera instances by azimuth
                       overlap; Doppler depth when the static path fails [Sec. 5.3]
``consistency``        P(d) peaks kept only where the received strength fits the class
                       at that depth (weak bounds) [Sec. 5.3, 9.1]
``radar_only``         radar-only mode when the camera fails: CFAR, DBSCAN, box,
                       range-bucketed car vs person/sign, one file per step [Sec. 7.2]
``radar_only_fit``     learns the radar-only classifier's thresholds from labelled
                       simulated captures (``data/radar_only_classifier.json``)
=====================  ===============================================================
"""
