"""FMCW radar: configuration, the MMWCAS array, signal processing and calibration.

``config``       :class:`RadarConfig` (chirp/frame parameters, derived quantities, presets)
``array``        :class:`AntennaArray` and :func:`mmwcas_array` (TX/RX/virtual positions)
``processing``   range FFT, static clutter removal, Doppler FFT, TDM-MIMO phase compensation
``beamforming``  angle estimators (FFT over the ULA, Bartlett, Capon), chosen by name
``cfar``         2-D CA- and OS-CFAR, peak detection with sub-bin interpolation
``detect``       whole-frame detection chain to range/azimuth/elevation/velocity/SNR
``calibration``  TI's channel calibration (frequency and phase) for the cascade board
"""
