"""Metamoran: camera-guided mmWave radar depth imaging.

The package follows the data flow of the paper (Prabhakara, Zhang et al., "A Hybrid
mmWave and Camera System for Long-Range Depth Imaging", arXiv 2106.07856):

``io``      capture bundles, MMWCAS binary files, calibration and result files
``radar``   FMCW configuration, the MMWCAS array, range/Doppler/angle processing, CFAR,
            TI channel calibration
``sim``     physically based scene simulator (radar I/Q, camera, vision error models, lidar)
``vision``  segmentation and monocular depth front-ends (files, transformers models)
``calib``   camera intrinsics and radar-camera extrinsics
``fusion``  the Metamoran pipeline (paper Sec. 5-7)
``runs``    the pipeline on capture folders into output folders, one or a batch
            (``run.json``, resume, local vision models, Dask)
``eval``    metrics and the paper's evaluation suite
``cli``     the ``metamoran`` command
"""

__version__ = "0.1.0"
