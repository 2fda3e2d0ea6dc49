"""The URDF's kinematic tree: where it branches among the movable joints, and the default tip.

A URDF is a tree of links. It *branches among the movable joints* at a link when two or more of
that link's child branches hold a movable joint (a base carrying two arms, a hand carrying two
fingers); a branch of fixed frames only (a tool frame, a camera mount) is no such branch. There
the default tip — the chain's last frame — is a guess, so :func:`default_tip` says where it
cannot be chosen and asks for ``robot.tip`` instead of letting a frame on some other branch
produce a misleading "the joints do not span a plane":

- the tip is given: it is used (and, with the planned joints not given, :func:`tip_chain`
  gives the movable joints on the way from the root to it);
- the planned joints are given and below the last of them the tree does not branch among the
  movable joints: the last frame below that joint is the tip (one leaf: unambiguous);
- otherwise the tree branches where robopath would have to guess: a
  :class:`~robopath.exceptions.FrameNameError` names the branches, their end links and joints,
  and the accepted ``robot.tip`` values.

A default tip that is in the last planned joint's branch, with the tree branching above the
planned joints only (a chain to one leaf), keeps working as before.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = ["Branch", "Fork", "LinkTree", "default_tip", "tip_chain", "MAX_LINK_LENGTH",
           "link_length_problem"]

#: The longest joint origin robopath accepts: a link's length [m] (the distance from its parent
#: link's frame to its own). The largest arms are tens of metres; beyond this a length is a typo
#: or a unit slip (millimetres), and in double precision it would swamp the other links (a
#: 1e30 m link makes a 0.4 m link round to 0).
MAX_LINK_LENGTH = 1e3


@dataclass(frozen=True)
class Branch:
    """One child branch of a :class:`Fork`.

    Attributes:
        ends: its leaf links, in URDF order.
        joints: its movable joints (mimic joints included), root to leaf.
    """

    ends: tuple[str, ...]
    joints: tuple[str, ...]

    def text(self) -> str:
        """``ends at link 'a_tip' (joints a_j1, a_j2)``."""
        where = " or ".join(repr(e) for e in self.ends)
        return (f"ends at link{'s' if len(self.ends) > 1 else ''} {where} "
                f"(joint{'s' if len(self.joints) > 1 else ''} {', '.join(self.joints)})")


@dataclass(frozen=True)
class Fork:
    """A link at which the tree branches among the movable joints.

    Attributes:
        link: the link's name.
        branches: its child branches that hold a movable joint (two or more).
    """

    link: str
    branches: tuple[Branch, ...]

    def text(self) -> str:
        """``the tree branches at link 'base': branch 1 ends at ..., branch 2 ends at ...``."""
        parts = ", ".join(f"branch {i} {b.text()}" for i, b in enumerate(self.branches, 1))
        return f"the tree branches at link {self.link!r}: {parts}"

    def ends(self) -> list[str]:
        """Every branch's leaf links, branch by branch."""
        return [e for b in self.branches for e in b.ends]

    def as_dict(self) -> dict:
        """Plain data (``robopath info --json``)."""
        return {"link": self.link, "branches": [{"ends": list(b.ends), "joints": list(b.joints)}
                                                for b in self.branches]}


class LinkTree:
    """The links of a Pinocchio model built from a URDF, as a tree.

    Args:
        model: the full model (every URDF joint; :attr:`RobotModel.full_model`).
    """

    def __init__(self, model: pin.Model) -> None:
        frames = model.frames
        self.order: list[str] = []                 # links in URDF (frame) order
        self.parent: dict[str, str] = {}           # link -> parent link
        self.joint: dict[str, tuple[str, bool]] = {}  # link -> (joint into it, movable)
        self.children: dict[str, list[str]] = {}
        self.length: dict[str, float] = {}         # link -> its joint origin's length [m]
        for f in range(1, len(frames)):
            fr = frames[f]
            if fr.type != pin.FrameType.BODY:
                continue
            self.order.append(fr.name)
            self.children.setdefault(fr.name, [])
            via = _previous(fr)
            if via <= 0 or frames[via].type not in (pin.FrameType.JOINT,
                                                    pin.FrameType.FIXED_JOINT):
                continue                           # a root link
            up = _previous(frames[via])
            if up <= 0 or frames[up].type != pin.FrameType.BODY:
                continue
            self.parent[fr.name] = frames[up].name
            self.joint[fr.name] = (frames[via].name, frames[via].type == pin.FrameType.JOINT)
            self.children.setdefault(frames[up].name, []).append(fr.name)
            # The joint's origin in the parent link's frame (the placements are in the parent
            # joint's frame; a movable joint's own placement is the model's jointPlacement).
            here = model.jointPlacements[fr.parentJoint] if frames[via].type == \
                pin.FrameType.JOINT else frames[via].placement
            self.length[fr.name] = float(np.linalg.norm(
                frames[up].placement.actInv(here).translation))
        self._rank = {name: i for i, name in enumerate(self.order)}
        self.forks: list[Fork] = [f for f in (self._fork(n) for n in self.order) if f]

    # ------------------------------------------------------------------ queries
    def subtree(self, link: str) -> list[str]:
        """``link`` and every link below it, in URDF order."""
        out, stack = [], [link]
        while stack:
            here = stack.pop()
            out.append(here)
            stack.extend(self.children.get(here, []))
        return sorted(out, key=self._rank.__getitem__)

    def path(self, link: str) -> list[str]:
        """The links from the root down to ``link`` (both included)."""
        out = [link]
        while out[-1] in self.parent:
            out.append(self.parent[out[-1]])
        return out[::-1]

    def movable_joints(self, links: list[str]) -> list[str]:
        """The movable joints leading into ``links``, in their order."""
        return [self.joint[n][0] for n in links if n in self.joint and self.joint[n][1]]

    def child_link(self, joint: str) -> str | None:
        """The link a joint moves (its child), or None."""
        return next((n for n, (j, _) in self.joint.items() if j == joint), None)

    def fork_at(self, link: str) -> Fork | None:
        """The :class:`Fork` at ``link``, if the tree branches there among movable joints."""
        return next((f for f in self.forks if f.link == link), None)

    def _fork(self, link: str) -> Fork | None:
        branches = []
        for child in self.children.get(link, []):
            below = self.subtree(child)
            joints = self.movable_joints(below)
            if joints:
                ends = tuple(n for n in below if not self.children.get(n))
                branches.append(Branch(ends, tuple(joints)))
        return Fork(link, tuple(branches)) if len(branches) >= 2 else None

    def link_of(self, model: pin.Model, frame: str) -> str | None:
        """The link a frame of ``model`` hangs on (the frame itself for a link)."""
        if not model.existFrame(frame):
            return None
        f = model.getFrameId(frame)
        while f > 0 and model.frames[f].type != pin.FrameType.BODY:
            f = _previous(model.frames[f])
        return model.frames[f].name if f > 0 else None


def link_length_problem(tree: LinkTree) -> tuple[str, float] | None:
    """The first link longer than :data:`MAX_LINK_LENGTH` (or not finite), as a sentence and
    its length [m]; None when every link is within it."""
    for link in tree.order:
        length = tree.length.get(link, 0.0)
        if length <= MAX_LINK_LENGTH:
            continue
        joint = tree.joint[link][0]
        what = f"{length:.6g} m" if np.isfinite(length) else f"a length of {length}"
        return (f"joint {joint!r} puts link {link!r} {what} from link {tree.parent[link]!r}: "
                f"robopath accepts links up to {MAX_LINK_LENGTH:g} m (URDF lengths are metres; "
                "a longer one is a typo or a unit slip, and would swamp the other links' "
                "lengths in double precision)", length)
    return None


def _previous(frame: pin.Frame) -> int:
    """A frame's parent frame (``parentFrame``; ``previousFrame`` in older Pinocchio)."""
    return int(frame.parentFrame if hasattr(frame, "parentFrame") else frame.previousFrame)


def tip_chain(tree: LinkTree, model: pin.Model, tip: str, movable: list[str]) -> list[str]:
    """The movable joints (of ``movable``, no mimics) from the root to the frame ``tip``."""
    link = tree.link_of(model, tip)
    if link is None:
        return []
    on_path = set(tree.movable_joints(tree.path(link)))
    return [j for j in movable if j in on_path]


def _choices(fork: Fork, extra: list[str]) -> str:
    names = extra + [e for e in fork.ends() if e not in extra]
    return ", ".join(f'"{n}"' for n in names)


def default_tip(tree: LinkTree, model: pin.Model, planned: list[str], joints_given: bool,
                fallback: str) -> tuple[str, str | None]:
    """The tip frame when ``robot.tip`` is not given (module docstring).

    Args:
        tree: the full model's links.
        model: the full model.
        planned: the planned joints, root to tip.
        joints_given: whether ``robot.joints`` named them (else they are the defaults).
        fallback: the chain's last frame (the default of an unbranched tree).

    Returns:
        ``(tip, problem)``: the frame to use, and None, or a sentence naming the branches and
        asking for ``robot.tip`` (where a guess would be needed; the tip is then a guess).
    """
    if not planned:
        return fallback, None
    start = tree.child_link(planned[-1])
    if start is None:
        return fallback, None
    below = tree.subtree(start)
    in_branch = tree.link_of(model, fallback) in below
    tip = fallback if in_branch else below[-1]        # the last link below the planned joints
    if not tree.forks:    # one movable chain: a last frame on a fixed side branch (a camera
        return tip, None  # mount on the shoulder) is not moved by the last joint: below it
    # Below the last planned joint, the way to the tip must not take one of several movable
    # branches (a finger of a hand).
    way = tree.path(tree.link_of(model, tip))
    way = way[way.index(start):]
    for here, nxt in zip(way[:-1], way[1:]):
        fork = tree.fork_at(here)
        if fork is not None and tree.movable_joints(tree.subtree(nxt)):
            return tip, (f"robot.tip is not given and {fork.text()}, below the planned joints "
                         f"{planned}; set robot.tip = \"<frame>\" (accepted: "
                         f"{_choices(fork, [here])})")
    # Every planned joint must move the tip: joints on two branches of a fork move no tip
    # together (the default joints of a base with two arms, say).
    tip_link = tree.link_of(model, tip)
    apart = [j for j in planned if tip_link not in tree.subtree(tree.child_link(j) or start)]
    if apart:
        split = next((f for f in tree.forks
                      if sum(any(j in b.joints for j in planned) for b in f.branches) >= 2), None)
        if split is not None:
            if joints_given:
                return tip, (f"robot.joints {planned} do not lie on one chain ({split.text()}): "
                             "no tip moves with all of them; plan the joints of one branch, "
                             "root to tip")
            return tip, (f"robot.tip is not given and {split.text()}; the default joints "
                         f"{planned} lie on different branches; set robot.tip = \"<frame>\" "
                         f"(accepted: {_choices(split, [])}); robot.joints then defaults to "
                         "the first two movable joints on its chain")
    if in_branch or joints_given:
        return tip, None
    # The default joints took one branch, the chain's last frame lies on another.
    fork = next((f for f in tree.forks if f.link in tree.path(start)), None)
    if fork is None:
        return fallback, None
    return tip, (f"robot.tip is not given and {fork.text()}; set robot.tip = \"<frame>\" "
                 f"(accepted: {_choices(fork, [])}); robot.joints then defaults to the first "
                 "two movable joints on its chain")
