"""The compiled model: flat, immutable arrays that the numba kernels consume.

``compile_model`` resolves names into indices, orders bodies from the root to the leaves, and
fills :class:`ModelArrays`. Fields (nb bodies, nq positions, nv velocities):

- ``parent`` (nb,) parent body index, −1 for the world; parents precede children
- ``jtype`` (nb,) joint type code (``mbs.base.codes``), ``qadr``/``vadr`` (nb,) first position /
  velocity index of the joint, −1 when it has none
- ``offset`` (nb,3) marker position in the parent frame [m]; ``mrot`` (nb,3,3) marker → parent
  rotation; ``axis`` (nb,3) joint axis in marker axes
- ``mass`` (nb,) [kg]; ``com`` (nb,3) mass centre in the body frame [m]; ``inertia_o`` (nb,3,3)
  inertia about the frame origin in body axes [kg·m²]
- ``sup_ptr`` (nb+1,), ``sup_idx``: velocity indices that move body b are
  ``sup_idx[sup_ptr[b]:sup_ptr[b+1]]`` (its ancestors' joints), sorted; ``own_ptr``,
  ``own_idx`` likewise its own (its joint's, then its modes'), made after every coordinate
  of its ancestors, so that they are the last of its support in the same order
- ``composite`` (nb,): 1 for a body whose subtree's mass matrix is gathered in composite
  inertias (``mbs.core.kernels_composite.composite_mass_matrix``; every body below it hangs
  from its parent's frame, not from a node of a flexible parent, and that is the cheaper way),
  2 for the root of such a subtree, 0 otherwise
- ``gravity`` (3,) [m/s²]
- ``pt_body`` (npt,), ``pt_pos`` (npt,3): named points
- spring–dampers ``sd_a``, ``sd_b`` (point indices), ``sd_k``, ``sd_d``, ``sd_rest`` (ns,3),
  ``sd_frame`` (ns,) 0 = world axes, 1 = axes of point a's body
- coordinate springs ``cs_q``, ``cs_v`` (nc,), ``cs_k``, ``cs_d``, ``cs_rest`` (nc,)
- coordinate force laws ``cf_v`` (nf,), ``cf_coeff`` (nf, degree+1)
- ``scal_q``, ``scal_v``: position/velocity index pairs of scalar coordinates (q̇ = v);
  ``quat_q``, ``quat_v``: first position/velocity index of each free joint
- partition (Eq. 13): ``free_v`` (nF,), ``presc_v``, ``presc_q`` (nP,), ``presc_kind`` (nP,),
  ``presc_par`` (nP, 8) law parameters, ``tab_ptr`` (nP+1,), ``tab_t``, ``tab_a``, ``tab_v``,
  ``tab_d``: sampled laws
- ``n_user_force``: 1 when a user generalized force is attached
- flexible bodies (floating frame of reference, ``mbs.flex.flexible``): ``body_ne`` (nb,) number of
  modes (0 for rigid), ``body_eq``/``body_ev`` first modal position/velocity index (−1),
  ``inv_ptr`` (nb+1,) into ``inv``, the concatenated packed inertia invariants;
  ``parent_node`` (nb,) node of a flexible parent carrying the joint's marker (−1: the frame);
  ``node_ptr`` (nb+1,) into ``node_s`` (nodes, 3); ``shape_ptr`` (nb+1,) into the flattened
  ``node_phi``/``node_psi`` (entry ``shape_ptr[b] + (3·k + a)·ne + i``); ``ne_max``
- loads carried at the nodes of flexible bodies (geometric stiffening from the bodies attached
  there, docs/formulation.md): entries ``ld_ptr[b]:ld_ptr[b+1]`` of flexible body b, each at
  node ``ld_node[e]``, carrying the bodies ``ld_body[ld_bptr[e]:ld_bptr[e+1]]`` (the subtree
  hanging from that node), with the unit-load stiffening ``ld_g[ld_gptr[e]:ld_gptr[e+1]]``
  (ne × ne, row-major); ``ld_com`` (nb, 3) each body's mass centre for its load (a flexible
  body's undeformed one) [m]
- ``armature`` (nv,) rotor inertia on each velocity coordinate (joints' ``armature``) [kg·m², kg]
- ``presc_slot`` (nv,): the position of each velocity coordinate in ``presc_v``, −1 when free
- ``tree_solver``: how the accelerations are solved for (:data:`SOLVERS`); 1 = the
  articulated-body algorithm (``mbs.core.kernels_aba``), None = the dense path
- the dense solve with condensed flexible bodies (``mbs.core.kernels_solve``): ``red_v`` the
  free coordinates that are no condensed mode; ``cd_body`` the condensed bodies (leaves whose
  modes are all free), ``cd_lptr`` into ``cd_linv`` their ``L_e⁻¹`` (``Me = L_e·L_eᵀ``, ne × ne
  row-major), ``cd_sup_ptr`` into ``cd_sup`` the positions in ``red_v`` of the coordinates that
  move them, ``cd_xptr`` each body's offset in the scratch ``Workspace.cd_x``; ``red_parent``
  the position in ``red_v`` of each one's nearest ancestor coordinate (−1 at a root) when the
  rest of M_FF is factored along the tree, empty when by Cholesky
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..base.codes import FREE, PRISMATIC
from ..base.errors import ModelError
from ..base.signatures import combine_user_forces
from ..flex.flexible import WORK_SIZE
from .base_motion import mounted
from .condensed import condensed_solve_arrays
from .elements import CoordinateForce, CoordinateSpring, SpringDamper
from .entry import evaluate
from .kernels_composite import composite_flags
from .prescribed import compile_prescribed

#: The most bodies :func:`compile_model` accepts unless told otherwise (keyword ``max_bodies``):
#: the mass matrix of a run is dense, nv × nv with up to 6 coordinates per body (0.8 GB for
#: 10 000 one-coordinate bodies), and its factorisation at each step grows with nv³.
MAX_BODIES = 10_000

#: The values of ``compile_model(..., solver=)``: ``"dense"`` assembles M, B, S and factors
#: M_FF (Eq. 13); ``"aba"`` runs the articulated-body algorithm, O(N), rigid trees only;
#: ``"auto"`` takes the ABA for a rigid model of at least :data:`ABA_MIN_NV` velocity
#: coordinates, the dense path otherwise. On the dense path ``"auto"`` also condenses the
#: modes of flexible leaves (:data:`CONDENSED`) and factors the rest along the tree where that
#: is cheaper (:data:`TREE`); ``"dense"`` factors all of M_FF as it is by Cholesky, the
#: cross-check of them all.
SOLVERS = ("auto", "dense", "aba", "condensed", "tree")
#: The dense path with the modal coordinates of every flexible body that is a leaf of the tree
#: (nothing hangs from it) and has all its modes free eliminated first, with its modal mass
#: factored at compile time (``mbs.core.kernels_solve``): the same accelerations, without the
#: cubic cost of the modes in the factorization. ``"auto"`` takes it for flexible models.
CONDENSED = "condensed"
#: The condensed dense path with the rest of M_FF factored along the tree of the coordinates,
#: M = Lᵀ·L without fill-in (Featherstone's sparse factorization; ``mbs.core.kernels_solve``):
#: flexible bodies and prescribed coordinates included, its cost Σ d²/2 over the coordinates
#: (d a coordinate's ancestors) instead of n³/6. ``"auto"`` takes it where that costs less than
#: half the Cholesky (``mbs.core.condensed.TREE_SHARE``): wide trees, not chains.
TREE = "tree"
#: The fewest velocity coordinates for which ``solver="auto"`` takes the articulated-body
#: algorithm. On the chain of ``python -m benchmarks.bench_chain`` the ABA costs 0.86, 0.84,
#: 0.59 and 0.46 times the dense path at 2, 4, 8 and 16 links: from 8 on it saves 40 % or
#: more, below it a few tenths of a µs, which do not pay for compiling both paths (a model on
#: the ABA path also compiles the assembly, for its M, B and S).
ABA_MIN_NV = 8


class ModelArrays(NamedTuple):
    nb: int
    nq: int
    nv: int
    parent: np.ndarray
    jtype: np.ndarray
    qadr: np.ndarray
    vadr: np.ndarray
    offset: np.ndarray
    mrot: np.ndarray
    axis: np.ndarray
    mass: np.ndarray
    com: np.ndarray
    inertia_o: np.ndarray
    sup_ptr: np.ndarray
    sup_idx: np.ndarray
    own_ptr: np.ndarray
    own_idx: np.ndarray
    composite: np.ndarray
    gravity: np.ndarray
    pt_body: np.ndarray
    pt_pos: np.ndarray
    sd_a: np.ndarray
    sd_b: np.ndarray
    sd_k: np.ndarray
    sd_d: np.ndarray
    sd_rest: np.ndarray
    sd_frame: np.ndarray
    cs_q: np.ndarray
    cs_v: np.ndarray
    cs_k: np.ndarray
    cs_d: np.ndarray
    cs_rest: np.ndarray
    cf_v: np.ndarray
    cf_coeff: np.ndarray
    scal_q: np.ndarray
    scal_v: np.ndarray
    quat_q: np.ndarray
    quat_v: np.ndarray
    free_v: np.ndarray
    presc_v: np.ndarray
    presc_q: np.ndarray
    presc_kind: np.ndarray
    presc_par: np.ndarray
    tab_ptr: np.ndarray
    tab_t: np.ndarray
    tab_a: np.ndarray
    tab_v: np.ndarray
    tab_d: np.ndarray
    n_user_force: int
    body_ne: np.ndarray
    body_eq: np.ndarray
    body_ev: np.ndarray
    parent_node: np.ndarray
    inv_ptr: np.ndarray
    inv: np.ndarray
    node_ptr: np.ndarray
    node_s: np.ndarray
    shape_ptr: np.ndarray
    node_phi: np.ndarray
    node_psi: np.ndarray
    ne_max: int
    ld_ptr: np.ndarray
    ld_node: np.ndarray
    ld_bptr: np.ndarray
    ld_body: np.ndarray
    ld_gptr: np.ndarray
    ld_g: np.ndarray
    ld_com: np.ndarray
    armature: np.ndarray
    presc_slot: np.ndarray
    red_v: np.ndarray
    red_parent: np.ndarray
    cd_body: np.ndarray
    cd_lptr: np.ndarray
    cd_linv: np.ndarray
    cd_sup_ptr: np.ndarray
    cd_sup: np.ndarray
    cd_xptr: np.ndarray
    #: 1 when the model has flexible bodies, None when it has none: a type, so that the
    #: kernels of a rigid model are compiled without the flexible-body kernels
    #: (:func:`mbs.core.kernels_assembly.assemble`)
    flexible: int | None
    #: 1 for the articulated-body algorithm, None for the dense path: a type, so that a model
    #: on the dense path compiles no ABA kernel (:func:`mbs.core.kernels.tree_accelerations`)
    tree_solver: int | None


class Workspace(NamedTuple):
    """Preallocated per-model scratch arrays; kernels write into them (MuJoCo's ``mjData``)."""

    q: np.ndarray  # (nq,) positions of the current evaluation
    v: np.ndarray  # (nv,) velocities
    # Pose arrays have nb + 1 rows: the last (index −1) is the world, fixed at rest.
    r: np.ndarray  # (nb+1,3) frame origins, world [m]
    A: np.ndarray  # (nb+1,3,3) rotations body → world
    J: np.ndarray  # (nb+1,6,nv) body velocity Jacobians: w_b = [ṙ (world); ω (body)] = J_b·v
    gam: np.ndarray  # (nb+1,6) velocity-product accelerations γ_b
    w: np.ndarray  # (nb+1,6) body velocities
    f: np.ndarray  # (nb+1,6) applied body wrenches [F (world); T (body)]; last row: world
    M: np.ndarray  # (nv,nv) mass matrix
    B: np.ndarray  # (nv,) velocity-dependent term
    S: np.ndarray  # (nv,) applied generalized forces
    L: np.ndarray  # (nv,nv) Cholesky factor of M_FF
    rhs: np.ndarray  # (nv,) right-hand side scratch
    qdd: np.ndarray  # (nv,) accelerations
    reaction: np.ndarray  # (nP,) generalized forces imposing the prescribed motion (Eq. 13)
    mot: np.ndarray  # (3,) scratch for a prescribed law (q, q̇, q̈)
    s3: np.ndarray  # (8,3) kinematics scratch vectors (rows named in kernels_scratch)
    s33: np.ndarray  # (6,3,3) kinematics scratch matrices (rows named in kernels_scratch)
    f3: np.ndarray  # (8,3) force-element scratch vectors (rows named in kernels_scratch)
    s6: np.ndarray  # (4,6) assembly scratch (rows named in kernels_scratch)
    Mb: np.ndarray  # (6,6) body mass matrix scratch
    sn: np.ndarray  # (nv,) solve scratch
    eye3: np.ndarray  # (3,3) identity (the world's rotation)
    zero3: np.ndarray  # (3,) zeros (the world's position and velocity)
    Mf: np.ndarray  # (6+ne_max, 6+ne_max) flexible body mass matrix
    hf: np.ndarray  # (6+ne_max,) its quadratic-velocity vector
    ff: np.ndarray  # (6+ne_max,) its applied generalized force
    gf: np.ndarray  # (6+ne_max,) M_b·γ_b + h_b − f_b scratch
    Kg: np.ndarray  # (ne_max, ne_max) geometric stiffness
    fa: np.ndarray  # (3,3) frame acceleration scratch (rows named in kernels_scratch)
    fw: np.ndarray  # (flexible.WORK_SIZE,) flexible-body kernel scratch
    Xp: np.ndarray  # (nb+1,3,3) X = A_p·ρ̃ of each body's joint (ṙ_b = ṙ_p − X·ω_p + …)
    Cp: np.ndarray  # (nb+1,3,3) C = (A_pm·R)ᵀ of each body's joint (ω_b = C·ω_p + …)
    Ic: np.ndarray  # (nb+1, 6+ne_max, 6+ne_max) composite inertias (kernels_composite)
    Fc: np.ndarray  # (6+ne_max,) an inertia times a Jacobian column (assembly, composite)
    # the articulated-body algorithm (kernels_aba): spatial vectors [ω; v] in body axes at the
    # body's origin; the last row (index −1) of the (nb+1) arrays is the world, at rest
    ab_rho: np.ndarray  # (nb+1,3) ρ: the body's origin from its parent's (parent axes) [m]
    ab_v: np.ndarray  # (nb+1,6) spatial velocities v_b
    ab_c: np.ndarray  # (nb+1,6) velocity-product accelerations c_b = c_J + v_b × v_J
    ab_a: np.ndarray  # (nb+1,6) spatial accelerations a_b
    ab_I: np.ndarray  # (nb+1,6,6) articulated inertias Iᴬ_b (reduced in place to Iᵃ)
    ab_p: np.ndarray  # (nb+1,6) articulated bias forces pᴬ_b
    ab_U: np.ndarray  # (nb+1,6) U = Iᴬ·S of a free scalar joint
    ab_D: np.ndarray  # (nb+1,) 1/D, D = Sᵀ·Iᴬ·S + armature, of a free scalar joint
    ab_u: np.ndarray  # (nb+1,) u = τ − Sᵀ·pᴬ of a free scalar joint
    ab_L: np.ndarray  # (nb+1,6,6) Cholesky factor of Iᴬ of a free (6-coordinate) joint
    ab_s6: np.ndarray  # (3,6) one body's vectors (rows named in kernels_scratch)
    ab_t66: np.ndarray  # (6,6) inertia-transform scratch
    ab_r66: np.ndarray  # (6,6) inertia-transform scratch
    cd_x: np.ndarray  # (cd_xptr[-1],) rows X_e = L_e⁻¹·C_eᵀ of the condensed solve
    cd_z: np.ndarray  # (nv,) z_e = L_e⁻¹·rhs_e at the condensed modes' indices


def new_workspace(m: ModelArrays) -> Workspace:
    nb, nq, nv, npres = m.nb, m.nq, m.nv, m.presc_v.size
    world_rotation = np.zeros((nb + 1, 3, 3))
    world_rotation[nb] = np.eye(3)  # slot −1 is the world frame
    return Workspace(
        q=np.zeros(nq), v=np.zeros(nv), r=np.zeros((nb + 1, 3)), A=world_rotation,
        J=np.zeros((nb + 1, 6, nv)), gam=np.zeros((nb + 1, 6)), w=np.zeros((nb + 1, 6)),
        f=np.zeros((nb + 1, 6)), M=np.zeros((nv, nv)), B=np.zeros(nv), S=np.zeros(nv),
        L=np.zeros((nv, nv)), rhs=np.zeros(nv), qdd=np.zeros(nv), reaction=np.zeros(npres),
        mot=np.zeros(3), s3=np.zeros((8, 3)), s33=np.zeros((6, 3, 3)), f3=np.zeros((8, 3)),
        s6=np.zeros((4, 6)), Mb=np.zeros((6, 6)), sn=np.zeros(nv), eye3=np.eye(3),
        zero3=np.zeros(3), Mf=np.zeros((6 + m.ne_max, 6 + m.ne_max)),
        hf=np.zeros(6 + m.ne_max), ff=np.zeros(6 + m.ne_max), gf=np.zeros(6 + m.ne_max),
        Kg=np.zeros((m.ne_max, m.ne_max)), fa=np.zeros((3, 3)), fw=np.zeros(WORK_SIZE),
        Xp=np.zeros((nb + 1, 3, 3)), Cp=np.zeros((nb + 1, 3, 3)),
        Ic=np.zeros((nb + 1, 6 + m.ne_max, 6 + m.ne_max)), Fc=np.zeros(6 + m.ne_max),
        ab_rho=np.zeros((nb + 1, 3)), ab_v=np.zeros((nb + 1, 6)), ab_c=np.zeros((nb + 1, 6)),
        ab_a=np.zeros((nb + 1, 6)), ab_I=np.zeros((nb + 1, 6, 6)), ab_p=np.zeros((nb + 1, 6)),
        ab_U=np.zeros((nb + 1, 6)), ab_D=np.zeros(nb + 1), ab_u=np.zeros(nb + 1),
        ab_L=np.zeros((nb + 1, 6, 6)), ab_s6=np.zeros((3, 6)), ab_t66=np.zeros((6, 6)),
        ab_r66=np.zeros((6, 6)), cd_x=np.zeros(max(int(m.cd_xptr[-1]), 1)),
        cd_z=np.zeros(nv),
    )


class CompiledModel:
    """An immutable compiled model: ``arrays`` for the kernels plus names and initial state.

    Attributes: ``name``, ``arrays`` (:class:`ModelArrays`), ``body_names``, ``q_names`` (nq),
    ``v_names`` (nv), ``q0`` (nq,), ``v0`` (nv,), ``point_names``, ``params`` (the builder's
    parameter record), ``user_force`` and ``user_motion`` (numba functions or None),
    ``prescribed_names`` (the prescribed coordinates, in partition order), ``spring_names``
    (the spring–dampers, in ``sd_*`` order), ``flexible`` (body name → its immutable
    :class:`~mbs.flex.flexible.FlexibleBodyData`, flexible bodies only) and ``visuals`` (body
    name → the visual entries of ``Model.add_visual``, a copy taken at compile time).
    """

    def __init__(self, *, name, arrays, body_names, q_names, v_names, q0, v0, point_names,
                 params, user_force, user_motion, prescribed_names, spring_names,
                 flexible, visuals):
        self.name = name
        self.arrays = arrays
        self.body_names = list(body_names)
        self.q_names = list(q_names)
        self.v_names = list(v_names)
        self.q0 = np.array(q0, dtype=float)
        self.v0 = np.array(v0, dtype=float)
        self.point_names = list(point_names)
        self.params = dict(params)
        self.user_force = user_force
        self.user_motion = user_motion
        self.prescribed_names = list(prescribed_names)
        self.spring_names = list(spring_names)
        self.flexible = dict(flexible)
        self.visuals = {body: [dict(e) for e in entries] for body, entries in visuals.items()}
        self._kernels: dict = {}
        self._user_pointers = None
        self._specialised = None  # its specialised right-hand side (mbs.core.specialise)
        self._spare_workspaces: list[Workspace] = []  # for runs, one after another
        for a in arrays:
            if isinstance(a, np.ndarray):
                a.flags.writeable = False

    @property
    def n_dof(self) -> int:
        """Number of velocity coordinates (free plus prescribed)."""
        return self.arrays.nv

    def body_index(self, name: str) -> int:
        return _lookup(name, self.body_names, "body")

    def q_index(self, name: str) -> int:
        return _lookup(name, self.q_names, "coordinate")

    def v_index(self, name: str) -> int:
        return _lookup(name, self.v_names, "velocity coordinate")

    def new_workspace(self) -> Workspace:
        return new_workspace(self.arrays)

    def borrow_workspace(self) -> Workspace:
        """A workspace for one run: the one a finished run gave back
        (:meth:`return_workspace`), else a new one. The kernels write every entry they read
        in each evaluation (and a model's zero entries are those of its structure, the same
        in every run), so a run's numbers do not depend on which it gets; runs at the same
        time (threads, a run inside another's callback) each get their own."""
        try:
            return self._spare_workspaces.pop()  # atomic: no two runs take the same one
        except IndexError:
            return new_workspace(self.arrays)

    def return_workspace(self, ws: Workspace) -> None:
        """Give back the workspace of a finished run, for the next one (one is kept)."""
        if not self._spare_workspaces:
            self._spare_workspaces.append(ws)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_spare_workspaces"] = []
        state["_kernels"] = {}  # compiled entry points and function addresses: this process only
        state["_user_pointers"] = None
        state["_specialised"] = None
        return state

    def __repr__(self) -> str:
        return (f"CompiledModel({self.name!r}: {self.arrays.nb} bodies, nq={self.arrays.nq}, "
                f"nv={self.arrays.nv}, prescribed={self.prescribed_names})")


def _lookup(name: str, names: list, kind: str) -> int:
    try:
        return names.index(name)
    except ValueError:
        raise KeyError(f"Invalid {kind} name {name!r}. Valid names: {names}") from None


def _topological_order(bodies: dict) -> list[str]:
    for b in bodies.values():
        if b.parent != "world" and b.parent not in bodies:
            raise ModelError(
                f"body '{b.name}': unknown parent '{b.parent}'. "
                f"Valid parents: {['world', *bodies]}"
            )
        if b.parent == b.name:
            raise ModelError(f"body '{b.name}': a body cannot be its own parent (cycle)")
    order: list[str] = []
    state: dict[str, int] = {}

    def visit(name: str, path: list[str]):
        if state.get(name) == 2:
            return
        if state.get(name) == 1:
            cyc = path[path.index(name):] + [name]
            raise ModelError(f"cycle in the kinematic tree: {' -> '.join(cyc)}")
        state[name] = 1
        parent = bodies[name].parent
        if parent != "world":
            visit(parent, [*path, name])
        state[name] = 2
        order.append(name)

    for name in bodies:
        visit(name, [])
    return order


def compile_model(model, *, max_bodies: int | None = None, solver: str = "auto",
                  previous: CompiledModel | None = None) -> CompiledModel:
    """Resolve and check ``model`` (an :class:`mbs.Model`) and return its compiled form;
    ``previous``: see :func:`recompile`.

    More than ``max_bodies`` bodies (default :data:`MAX_BODIES`) raise ModelError before any
    array is made. ``solver`` (one of :data:`SOLVERS`) chooses how the accelerations are
    solved for: ``"aba"`` (the articulated-body algorithm, O(N); rigid models only),
    ``"dense"`` (M_FF factored by Cholesky, Eq. 13), ``"condensed"`` (M_FF factored after the
    modes of flexible leaves are eliminated, :data:`CONDENSED`), ``"tree"`` (condensed, the
    rest factored along the tree of the coordinates, :data:`TREE`) or ``"auto"`` (the ABA for
    a rigid model with at least :data:`ABA_MIN_NV` velocity coordinates, else condensed with
    the tree factorization where it costs less than half the Cholesky).

    A moving base recorded on ``model`` (``mbs.excitation.ground.add_ground_motion``) is
    inserted here, between the world and what hangs from it (:func:`mbs.core.base_motion.mounted`);
    the builder's records are not changed.
    """
    if solver not in SOLVERS:
        raise ModelError(f"model '{model.name}': solver must be one of {list(SOLVERS)}, "
                         f"got {solver!r}")
    bodies, points = mounted(model)
    if not bodies:
        raise ModelError(f"model '{model.name}' has no bodies")
    limit = MAX_BODIES if max_bodies is None else int(max_bodies)
    if len(bodies) > limit:
        raise ModelError(f"model '{model.name}' has {len(bodies)} bodies, more than the limit of "
                         f"{limit} (its mass matrix is dense); raise it with "
                         f"compile_model(model, max_bodies=...) or mbs.core.compiled.MAX_BODIES")
    gravity = np.asarray(model.gravity, dtype=float)
    if gravity.shape != (3,) or not np.all(np.isfinite(gravity)):
        raise ModelError(f"model '{model.name}': gravity must be 3 finite components, "
                         f"got {model.gravity!r}")
    order = _topological_order(bodies)
    index = {name: i for i, name in enumerate(order)}
    nb = len(order)

    parent = np.full(nb, -1, dtype=np.int64)
    jtype = np.zeros(nb, dtype=np.int64)
    qadr = np.full(nb, -1, dtype=np.int64)
    vadr = np.full(nb, -1, dtype=np.int64)
    offset = np.zeros((nb, 3))
    mrot = np.zeros((nb, 3, 3))
    axis = np.zeros((nb, 3))
    mass = np.zeros(nb)
    com = np.zeros((nb, 3))
    inertia_o = np.zeros((nb, 3, 3))
    q_names: list[str] = []
    v_names: list[str] = []
    q0: list[float] = []
    v0: list[float] = []
    scal_q, scal_v, quat_q, quat_v = [], [], [], []
    body_dofs: list[list[int]] = []
    own_dofs: list[list[int]] = []
    body_ne = np.zeros(nb, dtype=np.int64)
    body_eq = np.full(nb, -1, dtype=np.int64)
    body_ev = np.full(nb, -1, dtype=np.int64)
    parent_node = np.full(nb, -1, dtype=np.int64)

    for i, name in enumerate(order):
        b = bodies[name]
        parent[i] = -1 if b.parent == "world" else index[b.parent]
        if b.parent_node is not None:
            pb = bodies.get(b.parent)
            if pb is None or pb.flex is None:
                raise ModelError(f"body '{name}': node={b.parent_node} needs a flexible parent, "
                                 f"but '{b.parent}' is not a flexible body")
            if not 0 <= b.parent_node < pb.flex.n_nodes:
                raise ModelError(f"body '{name}': node {b.parent_node} does not exist on "
                                 f"flexible body '{b.parent}' (nodes 0…{pb.flex.n_nodes - 1})")
            if b.joint.type_code in (PRISMATIC, FREE):
                raise ModelError(f"body '{name}': a joint on a node of flexible body "
                                 f"'{b.parent}' must be Fixed or Revolute")
            parent_node[i] = b.parent_node
        j = b.joint
        jtype[i] = j.type_code
        offset[i] = b.at
        mrot[i] = b.orientation
        axis[i] = j.axis_vector(name)
        mass[i] = b.mass
        com[i] = b.com
        c = b.com
        # Parallel-axis theorem: inertia about the frame origin, body axes.
        inertia_o[i] = b.inertia + b.mass * (c @ c * np.eye(3) - np.outer(c, c))
        qn, vn = j.coordinate_names(name)
        qi, vi = j.initial(name)
        own = []
        if j.nq:
            qadr[i] = len(q_names)
            vadr[i] = len(v_names)
            if j.type_code == FREE:
                quat_q.append(len(q_names))
                quat_v.append(len(v_names))
            else:
                for k in range(j.nq):
                    scal_q.append(len(q_names) + k)
                    scal_v.append(len(v_names) + k)
            own = list(range(len(v_names), len(v_names) + j.nv))
            q_names += qn
            v_names += vn
            q0 += list(qi)
            v0 += list(vi)
        ne = b.n_modes
        body_ne[i] = ne
        if ne:
            body_eq[i] = len(q_names)
            body_ev[i] = len(v_names)
            for k in range(ne):
                scal_q.append(len(q_names) + k)
                scal_v.append(len(v_names) + k)
            own = own + list(range(len(v_names), len(v_names) + ne))
            q_names += [f"{name}.{mn}" for mn in b.flex.mode_names]
            v_names += [f"{name}.{mn}" for mn in b.flex.mode_names]
            q0 += [0.0] * ne
            v0 += [0.0] * ne
        inherited = body_dofs[parent[i]] if parent[i] >= 0 else []
        body_dofs.append(sorted(inherited + own))
        own_dofs.append(sorted(own))

    for names, kind in ((q_names, "coordinate"), (v_names, "velocity coordinate")):
        seen = set()
        for n in names:
            if n in seen:
                raise ModelError(f"duplicate {kind} name '{n}'")
            seen.add(n)
    nq, nv = len(q_names), len(v_names)
    if nv == 0:
        raise ModelError(f"model '{model.name}' has no degrees of freedom")

    sup_ptr = np.zeros(nb + 1, dtype=np.int64)
    for i in range(nb):
        sup_ptr[i + 1] = sup_ptr[i] + len(body_dofs[i])
    sup_idx = np.array([d for dofs in body_dofs for d in dofs], dtype=np.int64)
    own_ptr = np.zeros(nb + 1, dtype=np.int64)
    for i in range(nb):
        own_ptr[i + 1] = own_ptr[i] + len(own_dofs[i])
    own_idx = np.array([d for dofs in own_dofs for d in dofs], dtype=np.int64)

    # Points.
    point_names = list(points)
    pt_body = np.zeros(len(point_names), dtype=np.int64)
    pt_pos = np.zeros((len(point_names), 3))
    for k, pname in enumerate(point_names):
        p = points[pname]
        if p.body != "world" and p.body not in index:
            raise ModelError(f"point '{pname}': unknown body '{p.body}'. "
                             f"Valid bodies: {['world', *order]}")
        if p.body != "world" and bodies[p.body].flex is not None:
            raise ModelError(f"point '{pname}': points on flexible body '{p.body}' are not "
                             "supported; attach a rigid body at one of its nodes instead")
        pt_body[k] = -1 if p.body == "world" else index[p.body]
        pt_pos[k] = p.position

    def point_index(owner: str, pname: str) -> int:
        if pname not in points:
            raise ModelError(f"{owner}: unknown point '{pname}'. Valid points: {point_names}")
        return point_names.index(pname)

    def coord_index(owner: str, cname: str) -> tuple[int, int]:
        if cname not in q_names:
            raise ModelError(f"{owner}: unknown coordinate '{cname}'. "
                             f"Valid coordinates: {q_names}")
        qi = q_names.index(cname)
        if qi not in scal_q:
            raise ModelError(f"{owner}: coordinate '{cname}' is part of a free joint's "
                             "quaternion; choose a scalar coordinate")
        return qi, scal_v[scal_q.index(qi)]


    sds = [f for f in model.forces.values() if isinstance(f, SpringDamper)]
    css = [f for f in model.forces.values() if isinstance(f, CoordinateSpring)]
    cfs = [f for f in model.forces.values() if isinstance(f, CoordinateForce)]
    sd_a = np.array([point_index(f"spring-damper '{s.name}'", s.point_a) for s in sds],
                    dtype=np.int64)
    sd_b = np.array([point_index(f"spring-damper '{s.name}'", s.point_b) for s in sds],
                    dtype=np.int64)
    sd_k = np.array([s.stiffness for s in sds]).reshape(-1, 3)
    sd_d = np.array([s.damping for s in sds]).reshape(-1, 3)
    sd_rest = np.array([s.rest for s in sds]).reshape(-1, 3)
    sd_frame = np.array([0 if s.frame == "world" else 1 for s in sds], dtype=np.int64)
    cs_idx = [coord_index(f"coordinate spring '{c.name}'", c.coord) for c in css]
    cf_idx = [coord_index(f"coordinate force '{c.name}'", c.coord) for c in cfs]
    deg = max([c.coeffs.size for c in cfs], default=1)
    cf_coeff = np.zeros((len(cfs), deg))
    for k, c in enumerate(cfs):
        cf_coeff[k, : c.coeffs.size] = c.coeffs


    presc = compile_prescribed(model, q_names, v_names, scal_q, scal_v, q0, v0)

    user_force = None
    if model.user_forces:

        user_force = combine_user_forces(model.user_forces)

    armature = np.zeros(nv)
    for i, name in enumerate(order):
        if vadr[i] >= 0:
            armature[vadr[i]] = bodies[name].joint.armature_value(name)

    inv_ptr = np.zeros(nb + 1, dtype=np.int64)
    node_ptr = np.zeros(nb + 1, dtype=np.int64)
    shape_ptr = np.zeros(nb + 1, dtype=np.int64)
    invs, nodes, phis, psis = [], [], [], []
    for i, name in enumerate(order):
        fb = bodies[name].flex
        if fb is None:
            inv_ptr[i + 1], node_ptr[i + 1], shape_ptr[i + 1] = (inv_ptr[i], node_ptr[i],
                                                                 shape_ptr[i])
            continue
        invs.append(fb.packed)
        nodes.append(fb.positions)
        phis.append(np.ascontiguousarray(fb.phi).ravel())
        psis.append(np.ascontiguousarray(fb.psi).ravel())
        inv_ptr[i + 1] = inv_ptr[i] + fb.packed.size
        node_ptr[i + 1] = node_ptr[i] + fb.n_nodes
        shape_ptr[i + 1] = shape_ptr[i] + phis[-1].size

    def cat(xs, shape):
        return np.ascontiguousarray(np.concatenate(xs)) if xs else np.zeros(shape)

    presc_slot = np.full(nv, -1, dtype=np.int64)
    presc_slot[presc["presc_v"]] = np.arange(presc["presc_v"].size)
    flexible = bool((body_ne > 0).any())
    if solver == "aba" and flexible:
        raise ModelError(f"model '{model.name}': solver='aba' takes rigid bodies only; "
                         f"flexible bodies {[n for n in order if bodies[n].flex is not None]} "
                         "need solver='dense' (or 'auto')")
    aba = solver == "aba" or (solver == "auto" and not flexible and nv >= ABA_MIN_NV)

    arrays = ModelArrays(
        nb=nb, nq=nq, nv=nv, parent=parent, jtype=jtype, qadr=qadr, vadr=vadr,
        offset=offset, mrot=mrot, axis=axis, mass=mass, com=com, inertia_o=inertia_o,
        sup_ptr=sup_ptr, sup_idx=sup_idx, own_ptr=own_ptr, own_idx=own_idx,
        composite=composite_flags(parent, parent_node, sup_ptr, own_ptr, body_ne),
        gravity=gravity, pt_body=pt_body,
        pt_pos=pt_pos,
        sd_a=sd_a, sd_b=sd_b, sd_k=sd_k, sd_d=sd_d, sd_rest=sd_rest, sd_frame=sd_frame,
        cs_q=np.array([c[0] for c in cs_idx], dtype=np.int64),
        cs_v=np.array([c[1] for c in cs_idx], dtype=np.int64),
        cs_k=np.array([c.stiffness for c in css], dtype=float),
        cs_d=np.array([c.damping for c in css], dtype=float),
        cs_rest=np.array([c.rest for c in css], dtype=float),
        cf_v=np.array([c[1] for c in cf_idx], dtype=np.int64), cf_coeff=cf_coeff,
        scal_q=np.array(scal_q, dtype=np.int64), scal_v=np.array(scal_v, dtype=np.int64),
        quat_q=np.array(quat_q, dtype=np.int64), quat_v=np.array(quat_v, dtype=np.int64),
        free_v=presc["free_v"], presc_v=presc["presc_v"], presc_q=presc["presc_q"],
        presc_kind=presc["kind"], presc_par=presc["par"], tab_ptr=presc["tab_ptr"],
        tab_t=presc["tab_t"], tab_a=presc["tab_a"], tab_v=presc["tab_v"], tab_d=presc["tab_d"],
        n_user_force=1 if user_force is not None else 0,
        body_ne=body_ne, body_eq=body_eq, body_ev=body_ev, parent_node=parent_node,
        inv_ptr=inv_ptr, inv=cat(invs, (0,)), node_ptr=node_ptr,
        node_s=cat(nodes, (0, 3)).reshape(-1, 3), shape_ptr=shape_ptr,
        node_phi=cat(phis, (0,)), node_psi=cat(psis, (0,)),
        ne_max=int(body_ne.max()) if nb else 0,
        **_carried_loads(order, bodies, parent, parent_node, com),
        armature=armature, presc_slot=presc_slot,
        **condensed_solve_arrays(solver in ("auto", CONDENSED, TREE),
                                 {"auto": None, TREE: True}.get(solver, False), parent,
                                 body_ne, body_ev, presc["free_v"], presc["presc_v"], sup_ptr,
                                 sup_idx, [bodies[name].flex for name in order]),
        flexible=1 if flexible else None,
        tree_solver=1 if aba else None,
    )
    cm = CompiledModel(
        name=model.name, arrays=arrays, body_names=order, q_names=q_names, v_names=v_names,
        q0=q0, v0=v0, point_names=point_names, params=model.params, user_force=user_force,
        user_motion=presc["user_motion"], prescribed_names=presc["names"],
        spring_names=[s.name for s in sds],
        flexible={name: bodies[name].flex for name in order if bodies[name].flex is not None},
        visuals=model.visuals,
    )
    if previous is not None and array_layout(cm.arrays) == array_layout(previous.arrays):
        cm._kernels = previous._kernels  # before the check, which evaluates through them
        if cm.user_force is previous.user_force and cm.user_motion is previous.user_motion:
            cm._user_pointers = previous._user_pointers
    _check_mass_matrix(cm)
    return cm


def array_layout(arrays: ModelArrays) -> tuple:
    """What the numba types of ``arrays`` depend on, field by field: dtype, dimensions,
    contiguity, alignment and writeability of each array, the Python type of each scalar.
    Two :class:`ModelArrays` of equal layout have equal ``numba.typeof``, so they run the same
    compiled entry points."""
    out = []
    for a in arrays:
        if isinstance(a, np.ndarray):
            f = a.flags
            out.append((a.dtype.str, a.ndim, f.c_contiguous, f.f_contiguous, f.aligned,
                        f.writeable))
        else:
            out.append(type(a))
    return tuple(out)


def recompile(previous: CompiledModel, model, *, max_bodies: int | None = None,
              solver: str = "auto") -> CompiledModel:
    """Compile ``model`` (:func:`compile_model`: the numbers it holds now, all checks) and let
    the result reuse what ``previous`` found once in this process: its compiled entry points
    when the arrays have the layout of ``previous``'s (:func:`array_layout`; the typed look-up
    of ~90 arrays is then not repeated), and its user-function addresses when the user force and
    motion are the same functions. A model of another layout is compiled as if ``previous``
    were not given. Used by parameter sweeps, which compile one model many times with other
    masses, stiffnesses or drive levels (the compile-time check of the mass matrix already
    runs through the reused entry points)."""
    return compile_model(model, max_bodies=max_bodies, solver=solver, previous=previous)


def _carried_loads(order: list[str], bodies: dict, parent: np.ndarray,
                   parent_node: np.ndarray, com: np.ndarray) -> dict:
    """The ``ld_*`` arrays: for each flexible body with stiffening, each node that carries
    bodies (their joints sit on it), the subtree hanging there and the node's unit-load
    geometric stiffness ``G_j`` (``FlexibleBodyData.load_stiffening``)."""
    nb = len(order)
    children: list[list[int]] = [[] for _ in range(nb)]
    for i in range(nb):
        if parent[i] >= 0:
            children[parent[i]].append(i)

    def subtree(i: int) -> list[int]:
        out, stack = [], [i]
        while stack:
            k = stack.pop()
            out.append(k)
            stack.extend(children[k])
        return sorted(out)

    ld_com = np.array(com, dtype=float, copy=True).reshape(nb, 3)
    ptr = np.zeros(nb + 1, dtype=np.int64)
    nodes, bptr, members, gptr, gs = [], [0], [], [0], []
    for i, name in enumerate(order):
        fb = bodies[name].flex
        if fb is not None:
            ld_com[i] = fb.masses @ fb.positions / fb.mass
        carried: dict[int, list[int]] = {}
        if fb is not None and np.any(fb.load_stiffening):
            for c in children[i]:
                if parent_node[c] >= 0:
                    carried.setdefault(int(parent_node[c]), []).extend(subtree(c))
        for node in sorted(carried):
            nodes.append(node)
            members.extend(sorted(carried[node]))
            bptr.append(len(members))
            gs.append(np.ascontiguousarray(fb.load_stiffening[node]).ravel())
            gptr.append(gptr[-1] + gs[-1].size)
        ptr[i + 1] = len(nodes)
    return dict(
        ld_ptr=ptr, ld_node=np.array(nodes, dtype=np.int64),
        ld_bptr=np.array(bptr, dtype=np.int64), ld_body=np.array(members, dtype=np.int64),
        ld_gptr=np.array(gptr, dtype=np.int64),
        ld_g=np.ascontiguousarray(np.concatenate(gs)) if gs else np.zeros(0),
        ld_com=ld_com)


def _check_mass_matrix(cm: CompiledModel) -> None:
    """The free block of M must be positive definite at the initial state; name the
    coordinate whose pivot fails (e.g. a massless body at the end of a chain)."""

    ws = cm.new_workspace()
    q0 = cm.q0.copy()
    for k in cm.arrays.quat_q:  # the first position index of a free joint; its quaternion at +3
        q0[k + 3:k + 7] /= np.linalg.norm(q0[k + 3:k + 7])
    evaluate(cm, ws, 0.0, q0, cm.v0, terms_only=True)
    fv = cm.arrays.free_v
    if fv.size == 0:
        return  # fully prescribed: an inverse-dynamics model
    mff = ws.M[np.ix_(fv, fv)]
    scale = max(np.abs(np.diag(mff)).max(), 1e-300)
    for k in range(len(fv)):
        sub = mff[: k + 1, : k + 1]
        if np.linalg.eigvalsh(sub)[0] <= 1e-12 * scale:
            raise ModelError(
                f"model '{cm.name}': the mass matrix is singular at the initial state — "
                f"coordinate '{cm.v_names[fv[k]]}' moves no mass or inertia (a massless body "
                "at the end of a chain, or a joint axis along which nothing can move)"
            )


__all__ = ["ABA_MIN_NV", "CONDENSED", "SOLVERS", "TREE", "CompiledModel", "ModelArrays",
           "Workspace", "array_layout", "compile_model", "recompile"]
