"""labsim: the simulated lab of Rocha, Dias & Carvalho in PyBullet (headless, ``p.DIRECT``).

Modules, one concept each:

* ``world`` — world files (TOML): bounds, static objects, start poses; ``load_world``.
* ``spawn`` / ``meshes`` — a world's PyBullet bodies; the textured box and cylinder meshes.
* ``transforms`` / ``solids`` / ``urdf`` — poses from roll-pitch-yaw; the world's closed solids;
  the collision solids of URDF files.
* ``groundtruth`` — voxel coverage of the world's solids; ``clearance`` — the floor clearance raster.
* ``textures`` — the deterministic surface textures shipped in ``assets/textures``.
* ``sim`` — ``Simulation``: a PyBullet client with the world and the robot team.
* ``robot`` — a Scout robot: sensor geometry, platform control (``move_to``).
* ``sonar`` — the ring of 16 ultrasonic range finders.
* ``camera`` / ``rangecam`` — the rendered stereo head and the ray-cast range camera.
* ``localization`` — the host's localization server (true poses or the ceiling camera).

labsim may import entromap; entromap never imports labsim.
"""
import entromap  # noqa: F401  (first: it keeps NumPy to the kernels every machine has, entromap.determinism)
