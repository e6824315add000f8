"""The engine's core: the model builder (bodies, joints, points, forces, prescribed laws),
``compile()`` into flat arrays, the numba kernels (kinematics, forces, assembly, partitioned
solve), their compiled entry points, and the numpy reference."""
