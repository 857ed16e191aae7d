"""PyBullet battery-pack world: scenes, threads, tools, sensors, scenarios and faults.

Reached only through :class:`domain.robot_backend.RobotBackend` (``sim.backend.PyBulletBackend``);
``sim.world.build_backend(load_scenario("pack16"), seed)`` builds one world per DIRECT client.

Modules: ``scenario`` (YAML schema and loader, library in ``scenarios/``), ``world`` (building),
``backend`` (the protocol, plus ``truth()`` and ``state_hash()`` for tests), ``thread_model``
(prismatic–revolute–gear fastener, faults), ``socket_coupling`` (socket on head), ``nut_runner``,
``gripper``, ``carrier`` (Cartesian stage) and ``arm_carrier`` (KUKA iiwa), ``tool_chain``,
``camera``, ``force_sensor``, ``pack`` (tray, covers, obstacles), ``activation`` (sleeping idle
bodies), ``shape_cache``, ``frames``, ``physics`` (client), ``truth``, ``scripted_unfastening``
(ground-truth reference motion) and ``speed_benchmark``. Hex sizes come from ``domain.iso_hex``.
"""
