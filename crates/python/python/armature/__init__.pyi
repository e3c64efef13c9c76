"""Type stubs of the `armature` package (the native module `armature._armature`).

Nodes are in the order of `armature inspect --json` "nodes" (depth-first pre-order:
roots in order, children in order); every index is a position in `Scene.names`.
Matrices are row-major float32 arrays in the column-vector convention
(`M @ [x, y, z, 1]`, translation in `M[:3, 3]`). Every array returned is a new array
(a copy), never a view of the scene.
"""

import os
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, "os.PathLike[str]"]
_NodeRef = Union[int, str]
_JointValue = Union[float, Sequence[float], npt.NDArray[np.floating[Any]]]

class LoadError(ValueError):
    """A file could not be loaded; `str()` is the CLI's one-line message (without
    `error: `)."""

class LoadWarning(UserWarning):
    """A problem that did not stop a load (issued through `warnings`)."""

class QposError(ValueError):
    """An MJCF qpos was refused (wrong length, NaN or infinite); the scene is unchanged."""

def load(
    path: _Path,
    *,
    scene: Optional[Union[int, str]] = None,
    packages: Optional[Mapping[str, _Path]] = None,
    allow_outside_root: bool = False,
    xacro_args: Optional[Mapping[str, str]] = None,
    quiet: bool = False,
    variant: Optional[str] = None,
    collada_up_axis: Literal["rviz", "honor"] = "rviz",
    collision: bool = False,
    mjcf_groups: Optional[Sequence[int]] = None,
) -> Scene:
    """Loads any file the `armature` CLI reads (glTF, GLB, RON, URDF, STL, OBJ, DAE).

    `scene`: which scene of a glTF file (index or name). `packages`: NAME -> folder for
    `package://NAME/...` (as `--package NAME=DIR`). `allow_outside_root`: let the file
    name files outside its folder. `xacro_args`: arguments of a `.xacro` file. `quiet`:
    do not issue warnings as `LoadWarning` (they are in `Scene.warnings` either way).
    `variant`: a glTF material variant by name (`--variant`). `collada_up_axis`: how a
    URDF's COLLADA meshes declaring a non-z up axis are turned: "rviz" draws them raw
    as RViz does, "honor" turns them z-up (`--collada-up-axis`). `collision`: a URDF's
    links carry their collision geometry instead of their visuals (`--collision`).
    `mjcf_groups`: the geom groups of an MJCF model to keep (`--mjcf-groups`).
    Raises `LoadError` (also for a bad `collada_up_axis`, or `mjcf_groups` for a file
    that is not MJCF). Releases the GIL while loading.
    """

class Scene:
    """A loaded scene (see `load`)."""

    def __len__(self) -> int:
        """The number of nodes."""
    @property
    def names(self) -> List[str]:
        """One name per node in `inspect --json` order; "" for an unnamed node."""
    @property
    def parents(self) -> npt.NDArray[np.int32]:
        """(N,) parent indices into `names`; -1 for a root."""
    @property
    def format(self) -> str:
        """"gltf", "glb", "ron", "urdf", "stl", "obj" or "collada"."""
    @property
    def warnings(self) -> List[str]:
        """The load's warnings."""
    def index(self, name: str) -> int:
        """The index of the first node named `name`; KeyError if none."""
    def local_matrices(self) -> npt.NDArray[np.float32]:
        """(N, 4, 4) local transforms, row-major."""
    def world_matrices(self) -> npt.NDArray[np.float32]:
        """(N, 4, 4) world matrices, row-major, always current."""
    def normal_matrices(self) -> npt.NDArray[np.float32]:
        """(N, 3, 3) inverse transposes of the world 3x3 parts (the cofactor matrix for a
        singular one)."""
    def bounds(self) -> Optional[Tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]]:
        """(min, max) world bounds of everything drawn, as `inspect` "bounds"; None when
        nothing is drawn."""
    def inspect(self) -> Dict[str, Any]:
        """The `armature inspect --json` document of the scene (same keys and values)."""

    # robots
    @property
    def joint_names(self) -> List[str]:
        """The movable, non-mimic joints, in `inspect` "joints" order."""
    @property
    def joint_limits(self) -> npt.NDArray[np.float64]:
        """(n, 2) lower, upper; -inf/inf where unbounded."""
    @property
    def joint_positions(self) -> Dict[str, Union[float, npt.NDArray[np.float32]]]:
        """name -> position (a float; an array for planar [x, y, θ] and floating
        [x, y, z, qx, qy, qz, qw] joints)."""
    def set_joints(self, mapping: Mapping[str, _JointValue]) -> None:
        """Sets joint positions, all or nothing (ValueError naming the joint for an
        unknown, fixed, mimic or out-of-limits joint; the scene is then unchanged)."""
    def forward_kinematics(self, q: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """(B, n) positions in `joint_names` order -> (B, N, 4, 4) world matrices. 1-DoF
        joints only. Does not change the scene; parallel over rows, GIL released."""

    # MJCF (ValueError on a scene that is not MJCF)
    @property
    def nq(self) -> int:
        """The length of MuJoCo's qpos."""
    @property
    def qpos0(self) -> npt.NDArray[np.float64]:
        """(nq,) MuJoCo's qpos0: every body at its XML pose."""
    @property
    def qpos(self) -> npt.NDArray[np.float64]:
        """(nq,) the current qpos (the last set_qpos/set_keyframe, joints moved by
        set_joints read back; quaternions unit, w x y z)."""
    @property
    def qpos_names(self) -> List[str]:
        """A name per qpos entry: the joint's, or NAME[w], NAME[x], ... for ball and free
        joints."""
    @property
    def mjcf_joint_names(self) -> List[str]:
        """Every MJCF joint in qpos order ("BODY/joint<k>" for an unnamed one)."""
    @property
    def keyframe_names(self) -> List[Optional[str]]:
        """The <keyframe> keys' names in file order (None for an unnamed key)."""
    def set_qpos(self, qpos: npt.ArrayLike) -> None:
        """Poses the model at MuJoCo's qpos (nq numbers: hinge radians, slide metres,
        ball w x y z, free x y z w x y z). All or nothing: QposError for a wrong length or
        a NaN/infinite value."""
    def set_keyframe(self, key: Union[int, str]) -> None:
        """Poses the model at a <keyframe> key by name or index; KeyError (naming the
        keys) for an unknown one."""

    # animation
    @property
    def animations(self) -> List[str]:
        """Animation names in file order; "" for an unnamed one."""
    @property
    def skin_count(self) -> int:
        """The number of skins in the file."""
    def pose(self, animation: Union[int, str], time: float = 0.0) -> None:
        """Poses the scene as `inspect --animation A --time T` does."""
    def morph_weights(self, node: _NodeRef) -> npt.NDArray[np.float32]:
        """(k,) morph weights the node draws with; empty without morph targets."""
    def skin_joints(self, skin: int) -> npt.NDArray[np.int32]:
        """(J,) the skin's joints as indices into `names`; -1 for one outside the scene."""
    def skin_joint_matrices(self, skin: int) -> npt.NDArray[np.float32]:
        """(J, 4, 4) world(joint) @ inverse_bind of skin `skin`, row-major."""

    # output
    def render(
        self,
        width: int = 800,
        height: int = 600,
        *,
        camera: Optional[Union[int, str]] = None,
        orbit: Optional[Tuple[float, float]] = None,
        background: Optional[Union[str, Tuple[int, int, int]]] = None,
    ) -> npt.NDArray[np.uint8]:
        """(height, width, 4) RGBA image, as `armature render` draws a still (after
        `pose(A, T)`: as `render --animation A --time T`)."""
    def save(self, path: _Path) -> List[str]:
        """Writes .gltf, .glb or .ron as `armature convert` does; returns its warnings."""
