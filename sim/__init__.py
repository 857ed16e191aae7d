"""PyBullet battery-pack world: scenes, threads, tools, sensors, scenarios and faults.

Primitives reach it only through :class:`domain.robot_backend.RobotBackend`; tests and benchmarks
also use :class:`sim.sim_control.SimControl` (snapshot, physics step, ground truth), which
``sim.backend.PyBulletBackend`` implements as well. ``sim.world.build_backend(load_scenario("pack16"),
seed)`` builds one world per DIRECT client.

Modules: ``scenario`` (YAML schema and loader, library in ``scenarios/``), ``world`` (building),
``backend`` (both protocols), ``sim_control`` (the simulator-only protocol), ``thread_model``
(prismatic–revolute–gear fastener, faults), ``socket_coupling`` (socket on head), ``nut_runner``,
``gripper``, ``carrier`` (Cartesian stage) and ``arm_carrier`` (KUKA iiwa), ``tool_chain``,
``camera``, ``force_sensor``, ``pack`` (tray, covers, obstacles), ``activation`` (sleeping idle
bodies), ``shape_cache``, ``physics`` (client), ``truth`` and ``doubles/`` (the scripted test-double
cell). Hex sizes come from ``domain.iso_hex``, rigid transforms from ``domain.frames``. The sim
speed bench and the truth-aimed reference unfastening it drives are in ``api.bench``.
"""
