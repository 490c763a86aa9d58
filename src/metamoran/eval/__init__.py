"""Evaluation: the paper's metrics, suites of scenes, a Dask runner and the report.

``metrics``  depth error summaries and the paper's modified Hausdorff imaging error
``runner``   one Dask task per scene, results cached by a hash of inputs and code
             version so an interrupted run resumes; failures are recorded, not fatal
``suite``    the ``paper`` suite (about 400 scenes) and stratified subsets
``scene``    how one scene is simulated/loaded, run and scored
``report``   ``results.json``, figures and ``report.md`` side by side with the paper
``figures``  the report's figures, mirroring the paper's (matplotlib, Agg backend)
"""
