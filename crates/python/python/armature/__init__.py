"""Armature from Python: load glTF, GLB, RON, URDF and mesh files into a scene graph,
read its hierarchy and matrices as numpy arrays, move robot joints, run batched forward
kinematics, pose animations, render and save.

>>> import armature
>>> s = armature.load("robot.urdf")                          # doctest: +SKIP
>>> s.set_joints({"elbow": 0.5})                             # doctest: +SKIP
>>> s.world_matrices()[s.index("tool0")][:3, 3]              # doctest: +SKIP

Nodes are in the order of ``armature inspect --json`` "nodes"; every index is a position
in ``Scene.names``. Matrices are row-major float32 arrays in the column-vector convention
(``M @ [x, y, z, 1]``, translation in ``M[:3, 3]``). Every array returned is a new array,
never a view of the scene.
"""

from ._armature import LoadError, LoadWarning, QposError, Scene, __version__, load

__all__ = ["LoadError", "LoadWarning", "QposError", "Scene", "__version__", "load"]
