"""Reading a URDF file: the XML check, the raw joint limits and the mimic relations."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from ..exceptions import URDFError

__all__ = ["check_urdf_file", "check_urdf_text", "urdf_joint_limits", "Mimic", "mimics",
           "quiet_stderr"]


class quiet_stderr:  # noqa: N801 - a context manager, used like a function
    """Keep a C library's messages (urdfdom's "Error: ... /project/urdfdom/...") off the
    terminal: file descriptor 2 goes to a temporary file while the block runs; ``text`` holds
    what was written, for robopath's own message."""

    def __enter__(self) -> "quiet_stderr":
        import os
        import sys
        import tempfile

        self.text = ""
        try:
            sys.stderr.flush()
            self._saved = os.dup(2)
        except (OSError, ValueError):  # no real fd 2 (embedded interpreters): nothing to hide
            self._saved = None
            return self
        self._tmp = tempfile.TemporaryFile()
        os.dup2(self._tmp.fileno(), 2)
        return self

    def __exit__(self, *exc) -> None:
        import os

        if self._saved is None:
            return
        os.dup2(self._saved, 2)
        os.close(self._saved)
        self._tmp.seek(0)
        self.text = self._tmp.read().decode("utf-8", "replace").strip()
        self._tmp.close()

    @property
    def first_line(self) -> str:
        """The first line the library wrote, or ''."""
        return self.text.splitlines()[0].strip() if self.text else ""


def check_urdf_file(path: Path) -> ET.Element:
    """Check that ``path`` exists and is URDF XML; return the XML root.

    Raises:
        URDFError: missing file, malformed XML, or a root element other than ``<robot>``.
    """
    if not path.is_file():
        raise URDFError(f"URDF file not found: {path}", str(path), file=str(path))
    return check_urdf_text(path.read_bytes(), path)


def check_urdf_text(text: str | bytes, path: Path) -> ET.Element:
    """Check URDF text (``path`` only names it in messages); return the XML root.

    Raises:
        URDFError: malformed XML, or a root element other than ``<robot>``.
    """
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise URDFError(f"{path}: malformed URDF XML ({err})", str(path), file=str(path)) from None
    if root.tag != "robot":
        raise URDFError(f"{path}: not a URDF file (root element <{root.tag}>, expected <robot>)",
                        root.tag, file=str(path))
    _check_tree(root, path)
    _check_numbers(root, path)
    return root


#: The numeric attributes of a link's and a joint's elements, and how many numbers each holds
#: (``(1, 3)``: either). The C++ parser prints an error for one it cannot read and drops the
#: whole element (an ``<inertial>`` then reads as a massless, inertia-free body).
_NUMBERS: dict[str, dict[str, tuple[int, ...]]] = {
    "mass": {"value": (1,)},
    "inertia": {k: (1,) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")},
    "origin": {"xyz": (3,), "rpy": (3,)},
    "axis": {"xyz": (3,)},
    "limit": {k: (1,) for k in ("lower", "upper", "effort", "velocity")},
    "mimic": {"multiplier": (1,), "offset": (1,)},
    "dynamics": {"damping": (1,), "friction": (1,)},
    "box": {"size": (3,)},
    "cylinder": {"radius": (1,), "length": (1,)},
    "capsule": {"radius": (1,), "length": (1,)},
    "sphere": {"radius": (1,)},
    "mesh": {"scale": (1, 3)},
}


def _check_numbers(root: ET.Element, path: Path) -> None:
    """Every number the parser reads must be one (:data:`_NUMBERS`).

    Raises:
        URDFError: naming the link or joint, the element, the attribute and its text.
    """
    for kind in ("link", "joint"):
        for owner in root.findall(kind):
            for el in owner.iter():
                for attr, counts in _NUMBERS.get(el.tag, {}).items():
                    text = el.get(attr)
                    if text is None:
                        continue
                    try:
                        count = len([float(v) for v in text.split()])
                    except ValueError:
                        count = -1
                    if count not in counts:
                        want = " or ".join(f"{c} number{'s' if c > 1 else ''}" for c in counts)
                        raise URDFError(f"{path}: {kind} {owner.get('name')!r}: <{el.tag} "
                                        f"{attr}=\"{text}\">: expected {want} (the URDF parser "
                                        "cannot read it and would ignore the element)", text,
                                        file=str(path))


def _check_tree(root: ET.Element, path: Path) -> None:
    """The links and joints must form a tree (the C++ parser crashes on some that do not).

    Raises:
        URDFError: a joint without parent or child, naming a missing link, joining a link to
            itself, a link with two parent joints, duplicate names, or a closed loop.
    """
    def fail(message: str, value: object) -> URDFError:
        return URDFError(f"{path}: {message}", value, file=str(path))

    links = [el.get("name") for el in root.findall("link")]
    if len(set(links)) != len(links):
        dup = next(n for n in links if links.count(n) > 1)
        raise fail(f"two links are named {dup!r}", dup)
    names = set(links)
    parent_of: dict[str, str] = {}
    joint_names = set()
    for j in root.findall("joint"):
        name = j.get("name")
        if name in joint_names:
            raise fail(f"two joints are named {name!r}", name)
        joint_names.add(name)
        parent, child = j.find("parent"), j.find("child")
        if parent is None or child is None or not parent.get("link") or not child.get("link"):
            raise fail(f"joint {name!r} needs <parent link=...> and <child link=...>", name)
        a, b = parent.get("link"), child.get("link")
        for link in (a, b):
            if link not in names:
                raise fail(f"joint {name!r} names a link {link!r} that does not exist", link)
        if a == b:
            raise fail(f"joint {name!r} joins link {a!r} to itself", name)
        if b in parent_of:
            raise fail(f"link {b!r} has two parent joints (a URDF is a tree)", b)
        parent_of[b] = a
    for link in names:  # walking up from any link must end at a root, not come back
        seen, here = set(), link
        while here in parent_of:
            if here in seen:
                raise fail(f"the joints close a loop through link {here!r} (a URDF is a tree)",
                           here)
            seen.add(here)
            here = parent_of[here]


def urdf_joint_limits(source: Path | str) -> dict[str, dict[str, float]]:
    """The ``<limit>`` of every joint as written in the URDF (SI units), with the attributes
    present.

    Pinocchio turns URDF limits into its own defaults (e.g. infinite for a missing one), so the
    raw values are read from the file: robopath must tell "0" from "absent". Read from the XML
    itself (yourdfpy gives the same values, a test checks it on every example-robot-data URDF,
    but importing it loads trimesh: 1.2 s, and trimesh's guarded imports swallow a Ctrl-C that
    arrives meanwhile).

    Args:
        source: the URDF file, or its text (already checked to be URDF XML).

    Returns:
        ``{joint name: {"lower", "upper", "velocity", "effort"}}`` with the attributes present.

    Raises:
        URDFError: a ``<limit>`` attribute that is not a number.
    """
    name = "the URDF" if isinstance(source, str) else str(source)
    try:
        root = ET.fromstring(source) if isinstance(source, str) else ET.parse(source).getroot()
    except (ET.ParseError, OSError) as err:
        raise URDFError(f"{name}: cannot read the joint limits ({err})", name, file=name) from None
    out: dict[str, dict[str, float]] = {}
    for joint in root.iter("joint"):
        limit = joint.find("limit")
        jname = joint.get("name")
        if limit is None or jname is None:
            continue
        try:
            out[jname] = {key: float(limit.get(key)) for key in
                          ("lower", "upper", "velocity", "effort") if limit.get(key) is not None}
        except (TypeError, ValueError):
            raise URDFError(f"joint {jname!r}: its <limit> attributes are not numbers", jname
                            ) from None
    return out


@dataclass(frozen=True)
class Mimic:
    """A ``<mimic>`` joint: ``q_joint = multiplier * q_directing + offset``.

    Attributes:
        joint: the mimic joint's name.
        directing: the joint it follows.
        multiplier: [-].
        offset: [rad or m].
        kind: the mimic joint's URDF type (``revolute``, ``prismatic``...).
    """

    joint: str
    directing: str
    multiplier: float
    offset: float
    kind: str = "revolute"


def mimics(root: ET.Element, path: Path) -> dict[str, Mimic]:
    """The mimic joints declared in a URDF, by name.

    Raises:
        URDFError: a mimic names a joint that does not exist, or one whose directing joint is
            itself a mimic or comes later in the file's kinematic tree (Pinocchio needs the
            directing joint first).
    """
    joints = root.findall("joint")
    order = {j.get("name"): i for i, j in enumerate(joints)}
    parent_of = {j.get("name"): (j.find("parent").get("link") if j.find("parent") is not None
                                 else None) for j in joints}
    child_of = {j.get("name"): (j.find("child").get("link") if j.find("child") is not None
                                else None) for j in joints}
    joint_by_child = {c: n for n, c in child_of.items()}

    def depth(name: str) -> int:
        d, seen = 0, set()
        while name in parent_of and name not in seen:
            seen.add(name)
            up = joint_by_child.get(parent_of[name])
            if up is None:
                break
            name, d = up, d + 1
        return d

    out: dict[str, Mimic] = {}
    for j in joints:
        el = j.find("mimic")
        if el is None:
            continue
        name, directing = j.get("name"), el.get("joint")
        if directing not in order:
            raise URDFError(f"{path}: joint {name!r} mimics {directing!r}, which is not a joint "
                            "of this URDF", name, file=str(path))
        try:
            mult = float(el.get("multiplier", "1"))
            off = float(el.get("offset", "0"))
        except ValueError:
            raise URDFError(f"{path}: joint {name!r}: <mimic> multiplier/offset are not numbers",
                            name, file=str(path)) from None
        out[name] = Mimic(name, directing, mult, off, str(j.get("type", "revolute")))
    for m in out.values():
        if m.directing in out:
            raise URDFError(f"{path}: joint {m.joint!r} mimics {m.directing!r}, itself a mimic "
                            "joint; chains of mimics are not supported", m.joint, file=str(path))
        if depth(m.directing) > depth(m.joint) or (depth(m.directing) == depth(m.joint) and
                                                   order[m.directing] > order[m.joint]):
            raise URDFError(f"{path}: joint {m.joint!r} mimics {m.directing!r}, which comes "
                            "later in the kinematic tree; a directing joint must come before "
                            "its mimics", m.joint, file=str(path))
    return out
