"""Scene simulator: capture bundles for users without a rig, the demo, tests and the
evaluation (paper Sec. 8-10 scenarios). Honest physics, not a toy.

Map of the package (radar side: sim-radar; camera side: sim-camera):

- :mod:`~metamoran.sim.scene` - :class:`Scene` / :class:`SceneObject` / ``Primitive``.
- :mod:`~metamoran.sim.geometry` - ray-castable primitives and object surfaces
  (car, person, stop sign, facade, fence, lamp post, tree, cart), ``cast_rays``.
- :mod:`~metamoran.sim.scatterers` - radar scattering centres: PO facets, GO curved
  panels, PO cylinders, lobed features, diffuse surfaces (aspect-dependent RCS).
- :mod:`~metamoran.sim.objects` - builders of scene objects (surfaces + scatterers):
  ``make_car``, ``make_person``, ``make_stop_sign`` and clutter (facades, lamp posts,
  fences, walls, rail cars, trees, carts, ground); ``with_ground_bounce`` adds the
  4-path ground multipath (image points, Fresnel/Ament asphalt reflection) to an object.
- :mod:`~metamoran.sim.link_budget` - TX power, element pattern, kT0 F fs noise, ADC
  scale (datasheet figures with sources).
- :mod:`~metamoran.sim.radar_signal` - closed-form FMCW IF samples from exact
  TX -> scatterer -> RX paths, TDM timing and motion, occlusion, IF filter, noise,
  int16 quantisation, channel mismatch: ``simulate_scene`` / ``simulate_frames``.
- :mod:`~metamoran.sim.camera`, :mod:`~metamoran.sim.vision_errors`,
  :mod:`~metamoran.sim.lidar` - render, segmentation / monocular-depth error models,
  VLP-16 sweep.
- :mod:`~metamoran.sim.scenarios` - named, seedable scenes: ``make_scene(name, seed=,
  index=)`` for depth-los, depth-plos, long-range-static, long-range-moving,
  radar-only, reflectivity, orientation.
- :mod:`~metamoran.sim.scene_file` - scenes placed by hand: ``read_scene_file(path)``
  (``docs/scene-file.md``, ``schemas/scene.json``) and ``scene_from_spec(spec, seed=)``.
- :mod:`~metamoran.sim.bundle` - ``simulate_capture(scenario, out_dir, seed=, index=)``
  writes one capture bundle (MMWCAS files + ``*.mmwave.json``, image, segmentation,
  mono depth, lidar, truth) via :mod:`metamoran.io.bundle`.

CLI: ``metamoran simulate (SCENARIO | --scene FILE) --out DIR [--seed N] [--count K]
[--frames F]``.
"""
