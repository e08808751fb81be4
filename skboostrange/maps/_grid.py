"""Labelled occupancy grids: loading (PNG/PGM + map_server YAML), poses, simulated scans."""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from os import PathLike
from pathlib import Path

import numpy as np
import yaml
from PIL import Image
from numpy.typing import ArrayLike
from sklearn.utils import check_random_state

__all__ = [
    "IPA_CLASS_VALUES",
    "LabelledMap",
    "load_labelled_map",
    "read_image",
]

#: The label encoding of the ipa_room_segmentation training maps (pixel value -> class).
IPA_CLASS_VALUES = {77: "room", 115: "corridor", 179: "doorway"}

FREE, OCCUPIED, UNKNOWN = 0, 1, 2

#: map_server's defaults, also written by :meth:`LabelledMap.save`.
_OCCUPIED_THRESH, _FREE_THRESH = 0.65, 0.196


# --------------------------------------------------------------------------------------
# image reading
# --------------------------------------------------------------------------------------
def _open_image(path):
    """Pixels of an image file as Pillow decodes them: (h, w) or (h, w, channels).

    8-bit images give uint8, 16-bit ones uint16 (PGM/PPM with a ``maxval`` other than
    255 or 65535 are scaled to that full range by Pillow). Alpha is dropped.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"path={str(path)!r} is not a file.")
    try:
        with Image.open(path) as img:
            img.load()
            mode = img.mode
            if mode in ("L", "I;16", "I;16B", "I;16L", "I;16N", "I", "F"):
                image = np.array(img)
            elif mode in ("1", "LA", "La"):
                image = np.array(img.convert("L"))
            else:  # palette, RGB(A), CMYK, YCbCr, ...: the colour channels
                image = np.array(img.convert("RGB"))
    except MemoryError:
        raise
    except Exception as exc:  # Pillow raises OSError, SyntaxError, ValueError, ...
        raise ValueError(f"{str(path)!r}: not a readable image ({exc}).") from exc
    if image.dtype.kind == "f":
        raise ValueError(
            f"{str(path)!r}: floating-point pixels (mode {mode!r}); a map image needs "
            "8- or 16-bit integer pixels."
        )
    if image.dtype != np.uint8:
        lo, hi = (int(image.min()), int(image.max())) if image.size else (0, 0)
        if lo < 0 or hi > 65535:
            raise ValueError(
                f"{str(path)!r}: pixel values in [{lo}, {hi}] (mode {mode!r}); a map "
                "image needs 8- or 16-bit pixels (0..65535)."
            )
        image = image.astype(np.uint16)
    if image.ndim == 2 and 0 in image.shape:
        raise ValueError(f"{str(path)!r}: the image is empty (shape {image.shape}).")
    return image


def _write_pgm(path, image):
    """Write a binary PGM (8-bit, or 16-bit for uint16 pixels) with Pillow."""
    image = np.ascontiguousarray(image)
    if image.dtype != np.uint16:
        image = image.astype(np.uint8)
    Image.fromarray(image).save(path, format="PPM")


def read_image(path):
    """Read a grey-level map image (PNG, PGM, or anything Pillow reads) as an array.

    Images are decoded by Pillow. Colour images are converted to grey by averaging the
    red, green and blue channels (as ROS ``map_server`` does); an alpha channel is
    dropped. 16-bit images keep their 16 bits; a PGM whose ``maxval`` is neither 255
    nor 65535 is scaled to that full range.

    Parameters
    ----------
    path : str or path-like
        The image file.

    Returns
    -------
    image : ndarray of shape (height, width)
        Pixel values, uint8 for 8-bit images and uint16 for 16-bit ones, row 0 at the
        top.

    Raises
    ------
    FileNotFoundError
        When ``path`` is not a file.
    ValueError
        Naming the file, when it is not a readable image (truncated, garbage, unknown
        format), is empty, or holds floating-point or more than 16-bit pixels.

    See Also
    --------
    load_labelled_map : Read an occupancy grid and a label image into a map.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from skboostrange.maps import read_image
    >>> path = os.path.join(tempfile.mkdtemp(), "m.pgm")
    >>> with open(path, "wb") as f:
    ...     _ = f.write(b"P5 3 2 255\\n" + bytes([0, 255, 0, 255, 255, 255]))
    >>> read_image(path)
    array([[  0, 255,   0],
           [255, 255, 255]], dtype=uint8)
    """
    image = _open_image(path)
    if image.ndim == 3:
        image = np.rint(image[..., :3].mean(axis=2)).astype(image.dtype)
    return image


def _number(value, where, *, positive=False, unit=False, text=True):
    """``value`` as a finite float; with ``text`` a numeric string too (YAML quoting
    does not change what map_server reads, and PyYAML reads ``1e-3``, without a dot,
    as a string)."""
    if (isinstance(value, (bool, np.bool_)) or value is None
            or (isinstance(value, str) and not text)):
        raise ValueError(f"{where} must be a number, got {value!r}.")
    try:
        number = float(value.strip() if isinstance(value, str) else value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{where} must be a number, got {value!r}.") from None
    if not math.isfinite(number):
        raise ValueError(f"{where} must be finite, got {value!r}.")
    if positive and not number > 0:
        raise ValueError(f"{where} must be positive, got {value!r}.")
    if unit and not 0 <= number <= 1:
        raise ValueError(f"{where} must lie in [0, 1], got {value!r}.")
    return number


def _origin(value, where, text=True):
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise ValueError(f"{where} must be a sequence of 2 or 3 numbers, got {value!r}.")
    if len(value) not in (2, 3):
        raise ValueError(f"{where} must have 2 or 3 values, got {value!r}.")
    origin = tuple(_number(v, where, text=text) for v in value)
    if len(origin) == 2:
        origin = origin + (0.0,)
    if origin[2] != 0.0:
        raise ValueError(f"{where}: yaw={origin[2]!r} is not supported; only axis-aligned "
                         "maps (yaw 0).")
    return origin


def _flag(value, where):
    """map_server's ``negate``: a boolean or 0/1 (also as strings)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.strip().lower() in ("0", "1", "true", "false"):
        return value.strip().lower() in ("1", "true")
    raise ValueError(f"{where} must be 0, 1, true or false, got {value!r}.")


def _pixel_value(value, where):
    if isinstance(value, str):
        value = value.strip()
        if value.lstrip("+-").isdigit():
            value = int(value)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral) \
            or not 0 <= value <= 65535:
        raise ValueError(f"{where} must map pixel values 0..65535 to classes, got "
                         f"the key {value!r}.")
    return int(value)


def _class_values(mapping, where):
    """A non-empty ``{pixel value: class name}`` dict, checked, in the given order."""
    if not isinstance(mapping, dict) or not mapping:
        raise ValueError(f"{where} must map at least one pixel value to a class, got "
                         f"{mapping!r}.")
    out = {}
    for value, name in mapping.items():
        value = _pixel_value(value, where)
        if not isinstance(name, str):
            raise ValueError(f"{where}: the class of pixel value {value} must be a "
                             f"string, got {name!r}.")
        out[value] = name
    return out


def _parse_map_yaml(path):
    """Parse a ROS map_server YAML file into checked fields.

    Returns a dict with ``image`` (a Path relative to the file's folder when not
    absolute) and, for the keys present, ``resolution``, ``origin``, ``negate``,
    ``occupied_thresh``, ``free_thresh``, ``mode`` and the ``labels`` extension
    (``{"image": Path, "class_values": dict}``). Every problem raises a ValueError
    naming the file and the field.
    """
    path = Path(path)
    name = repr(str(path))
    try:
        meta = yaml.safe_load(path.read_bytes())
    except yaml.YAMLError as exc:
        raise ValueError(f"{name} is not a valid YAML file: {exc}") from None
    except RecursionError:
        raise ValueError(f"{name} is not a valid YAML file: nested too deeply.") from None
    if not isinstance(meta, dict) or "image" not in meta:
        raise ValueError(f"{name} is not a map_server YAML file (no 'image' field).")

    def image_path(value, field):
        if not isinstance(value, str) or not value.strip() or "\0" in value:
            raise ValueError(f"{name}: field {field!r} must be an image file name, got "
                             f"{value!r}.")
        p = Path(value.strip())
        return p if p.is_absolute() else path.parent / p

    out = {"image": image_path(meta["image"], "image")}
    if "resolution" in meta:
        out["resolution"] = _number(meta["resolution"], f"{name}: field 'resolution'",
                                    positive=True)
    if "origin" in meta:
        out["origin"] = _origin(meta["origin"], f"{name}: field 'origin'")
    if "negate" in meta:
        out["negate"] = _flag(meta["negate"], f"{name}: field 'negate'")
    for field in ("occupied_thresh", "free_thresh"):
        if field in meta:
            out[field] = _number(meta[field], f"{name}: field {field!r}", unit=True)
    if "mode" in meta:
        mode = meta["mode"]
        if mode not in ("trinary", "scale"):
            raise ValueError(
                f"{name}: field 'mode' is {mode!r}; this reader supports 'trinary' and "
                "'scale' (read as trinary), not 'raw'."
            )
        out["mode"] = mode
    if "labels" in meta:
        section = meta["labels"]
        if not isinstance(section, dict) or "image" not in section:
            raise ValueError(f"{name}: field 'labels' must be a mapping with 'image' and "
                             f"'class_values', got {section!r}.")
        out["labels"] = {
            "image": image_path(section["image"], "labels.image"),
            "class_values": _class_values(section.get("class_values"),
                                          f"{name}: field 'labels.class_values'"),
        }
    return out


# --------------------------------------------------------------------------------------
# the labelled map
# --------------------------------------------------------------------------------------
class LabelledMap:
    """An occupancy grid with an optional place label per cell.

    The grid follows the ROS ``map_server`` conventions: row 0 of the arrays is the top
    of the image, ``origin`` is the world pose ``(x, y, yaw)`` of the lower-left corner of
    the lower-left cell, and ``resolution`` is the side of a cell in metres. World
    coordinates of the centre of the cell in row ``r`` and column ``c`` are
    ``x = origin_x + (c + 0.5) * resolution`` and
    ``y = origin_y + (height - 1 - r + 0.5) * resolution``.

    Parameters
    ----------
    occupancy : array-like of shape (height, width)
        Cell states: 0 free, 1 occupied, 2 unknown (booleans are read as
        occupied=True).
    resolution : float, default=0.05
        Metres per cell (finite and positive).
    origin : sequence of 2 or 3 floats, default=(0, 0, 0)
        World pose of the lower-left corner (finite); a non-zero yaw is not supported.
    labels : array-like of shape (height, width) of int, default=None
        Class index per cell into ``classes``, -1 for cells without a class.
    classes : sequence of str, default=None
        The class names, required with ``labels``.

    Attributes
    ----------
    shape : tuple of int
        ``(height, width)``.
    free : ndarray of bool
        The free cells.

    See Also
    --------
    load_labelled_map : Read a map from image files.
    skboostrange.datasets.make_floor_plan : Generate a labelled floor plan.

    References
    ----------
    .. [1] J. Amanatides and A. Woo, "A fast voxel traversal algorithm for ray
       tracing", Eurographics 1987 (the grid traversal of :meth:`simulate_scans`).

    Examples
    --------
    >>> import numpy as np
    >>> from skboostrange.maps import LabelledMap
    >>> occ = np.ones((20, 20), dtype=np.uint8); occ[1:-1, 1:-1] = 0
    >>> m = LabelledMap(occ, resolution=0.1)
    >>> poses = m.sample_poses("stride", stride=9)
    >>> scans = m.simulate_scans(poses, n_beams=8)
    >>> scans.shape
    (4, 8)
    >>> float(scans.ranges.min().round(3)), scans.poses.shape
    (0.05, (4, 3))
    """

    def __init__(self, occupancy: ArrayLike, *, resolution: float = 0.05,
                 origin: Sequence[float] = (0.0, 0.0, 0.0),
                 labels: ArrayLike | None = None,
                 classes: Sequence[str] | None = None) -> None:
        occupancy = np.asarray(occupancy)
        if occupancy.ndim != 2 or occupancy.size == 0:
            raise ValueError(
                f"occupancy must be a non-empty 2D array, got shape {occupancy.shape}."
            )
        if occupancy.dtype == bool:
            occupancy = occupancy.astype(np.uint8)
        bad = ~np.isin(occupancy, (FREE, OCCUPIED, UNKNOWN))
        if bad.any():
            raise ValueError(
                "occupancy values must be 0 (free), 1 (occupied) or 2 (unknown); got "
                f"{np.unique(occupancy[bad])[:5].tolist()}."
            )
        if (not isinstance(resolution, numbers.Real) or isinstance(resolution, bool)
                or not math.isfinite(resolution) or not resolution > 0):
            raise ValueError(
                f"resolution must be a finite positive number, got {resolution!r}."
            )
        if (isinstance(origin, (str, bytes)) or not hasattr(origin, "__len__")
                or not all(isinstance(v, numbers.Real) and not isinstance(v, bool)
                           for v in origin)):
            raise ValueError(f"origin must be a sequence of 2 or 3 numbers, got {origin!r}.")
        origin = _origin(origin, "origin", text=False)
        self.occupancy = occupancy.astype(np.uint8)
        self.resolution = float(resolution)
        self.origin = origin
        if labels is not None:
            labels = np.asarray(labels)
            if labels.shape != occupancy.shape:
                raise ValueError(
                    f"labels has shape {labels.shape}, occupancy has {occupancy.shape}."
                )
            if classes is None:
                raise ValueError("classes is required when labels is given.")
            classes = np.asarray(list(classes), dtype=object)
            labels = labels.astype(np.intp)
            if labels.min() < -1 or labels.max() >= len(classes):
                raise ValueError(
                    f"labels must index classes (-1..{len(classes) - 1}), got values in "
                    f"[{labels.min()}, {labels.max()}]."
                )
        self.labels = labels
        self.classes = classes

    # ------------------------------------------------------------------ geometry
    @property
    def shape(self):
        return self.occupancy.shape

    @property
    def free(self):
        return self.occupancy == FREE

    def __repr__(self):
        h, w = self.shape
        cls = "" if self.classes is None else f", classes={list(self.classes)}"
        return (f"LabelledMap({h}x{w} cells, resolution={self.resolution:g} m, "
                f"origin={self.origin[:2]}{cls})")

    def cell_to_world(self, rows, cols):
        """World ``(x, y)`` of the centres of cells ``(rows, cols)``."""
        rows = np.asarray(rows, dtype=np.float64)
        cols = np.asarray(cols, dtype=np.float64)
        x = self.origin[0] + (cols + 0.5) * self.resolution
        y = self.origin[1] + (self.shape[0] - 1 - rows + 0.5) * self.resolution
        return x, y

    def world_to_cell(self, x, y):
        """Cell ``(rows, cols)`` containing world points ``(x, y)`` (may be outside)."""
        col = np.floor((np.asarray(x, dtype=np.float64) - self.origin[0]) / self.resolution)
        vy = np.floor((np.asarray(y, dtype=np.float64) - self.origin[1]) / self.resolution)
        return (self.shape[0] - 1 - vy).astype(np.intp), col.astype(np.intp)

    def crop(self, rows=slice(None), cols=slice(None)):
        """A new map restricted to ``occupancy[rows, cols]``, with the origin moved."""
        rows = rows if isinstance(rows, slice) else slice(*rows)
        cols = cols if isinstance(cols, slice) else slice(*cols)
        r0, r1, _ = rows.indices(self.shape[0])
        c0, c1, _ = cols.indices(self.shape[1])
        ox = self.origin[0] + c0 * self.resolution
        oy = self.origin[1] + (self.shape[0] - r1) * self.resolution
        return LabelledMap(
            self.occupancy[r0:r1, c0:c1], resolution=self.resolution, origin=(ox, oy, 0.0),
            labels=None if self.labels is None else self.labels[r0:r1, c0:c1],
            classes=self.classes,
        )

    def save(self, directory, name, *, class_values=None):
        """Write the map as map_server files: ``name.pgm``, ``name.yaml`` and labels.

        The occupancy image uses map_saver's values (0 occupied, 254 free, 205
        unknown) and the YAML map_saver's fields (``negate: 0``, thresholds 0.65 and
        0.196), so ROS ``map_server`` reads the grid as well. The label image
        ``name_labels.pgm`` uses ``class_values`` (default: the ipa encoding) and, for
        cells without a class, a pixel value that is neither 0 nor a class value (255
        when free); it is 16-bit when a pixel value exceeds 255. The YAML also names
        the label image and the classes in a ``labels`` field (``image`` and
        ``class_values`` in the map's class order), which map_server ignores.

        ``load_labelled_map(yaml_path)`` gives the map back exactly: occupancy,
        labels (on every cell, also on occupied or unknown ones), classes in the same
        order, resolution and origin (written with ``repr``, so every float survives).
        Passing the label image explicitly, ``load_labelled_map(yaml_path,
        labels_path)``, applies the usual rules for foreign label images instead
        (cells that are not free get no class).

        Parameters
        ----------
        directory : str or path-like
            Existing folder.
        name : str
            File stem (no folder separators).
        class_values : dict of int -> str, default=None
            Pixel value (0..65535) per class; default :data:`IPA_CLASS_VALUES`.
            Only the map's classes are written.

        Returns
        -------
        yaml_path, labels_path : pathlib.Path
            The YAML file and the label image (None without labels).

        Examples
        --------
        >>> import numpy as np, tempfile
        >>> from skboostrange.maps import LabelledMap, load_labelled_map
        >>> occ = np.array([[1, 1, 1], [1, 0, 2]])
        >>> m = LabelledMap(occ, resolution=0.05, origin=(-1.5, 2.0),
        ...                 labels=[[-1, -1, -1], [-1, 0, -1]], classes=["room"])
        >>> yaml_path, labels_path = m.save(tempfile.mkdtemp(), "m")
        >>> back = load_labelled_map(yaml_path)
        >>> back.occupancy.tolist(), back.labels.tolist(), back.origin
        ([[1, 1, 1], [1, 0, 2]], [[-1, -1, -1], [-1, 0, -1]], (-1.5, 2.0, 0.0))
        """
        directory = Path(directory)
        if not directory.is_dir():
            raise FileNotFoundError(f"directory={str(directory)!r} is not a folder.")
        if (not isinstance(name, str) or not name or name in (".", "..")
                or any(c in name for c in "/\\\0")):
            raise ValueError(f"name must be a file stem without folders, got {name!r}.")
        grey = np.choose(self.occupancy, [254, 0, 205]).astype(np.uint8)
        _write_pgm(directory / f"{name}.pgm", grey)
        meta = {
            "image": f"{name}.pgm",
            "resolution": float(self.resolution),
            "origin": [float(v) for v in self.origin],
            "negate": 0,
            "occupied_thresh": _OCCUPIED_THRESH,
            "free_thresh": _FREE_THRESH,
            "mode": "trinary",
        }
        labels_path = None
        if self.labels is not None:
            mapping = _class_values(
                IPA_CLASS_VALUES if class_values is None else dict(class_values),
                "class_values")
            value_of = {}
            for v, c in mapping.items():
                value_of.setdefault(c, v)
            missing = [c for c in self.classes if c not in value_of]
            if missing:
                raise ValueError(f"class_values has no pixel value for {missing!r}.")
            used = [value_of[c] for c in self.classes]
            wide = max(used) > 255 or len(set(used) | {0}) >= 256
            top = 65535 if wide else 255
            taken = set(used) | {0}
            none = top if top not in taken else max(set(range(1, top + 1)) - taken)
            dtype = np.uint16 if wide else np.uint8
            lut = np.array(used + [none], dtype=dtype)
            labels_path = directory / f"{name}_labels.pgm"
            _write_pgm(labels_path, lut[self.labels])  # -1 picks the trailing value
            meta["labels"] = {
                "image": labels_path.name,
                "class_values": {value_of[c]: str(c) for c in self.classes},
            }
        yaml_path = directory / f"{name}.yaml"
        yaml_path.write_text(
            # ASCII with escapes: PyYAML writes some characters (U+0085) raw otherwise
            # and reads them back as line breaks
            yaml.safe_dump(meta, sort_keys=False, default_flow_style=None)
        )
        return yaml_path, labels_path

    # ------------------------------------------------------------------ poses
    def sample_poses(self, method="stride", *, stride=10, n_poses=None, classes=None,
                     mask=None, random_state=None):
        """Robot positions on free cells.

        Parameters
        ----------
        method : {"stride", "random", "all"}, default="stride"
            ``"stride"``: the free cells whose row and column are multiples of
            ``stride``; ``"random"``: ``n_poses`` free cells drawn without replacement;
            ``"all"``: every free cell.
        stride : int, default=10
            Step in cells for ``"stride"``.
        n_poses : int, default=None
            Number of cells for ``"random"`` (all cells when larger than their count).
        classes : sequence of str, default=None
            Keep only cells labelled with one of these classes (with ``labels``; cells
            without a class are always dropped when the map has labels).
        mask : array-like of bool of shape (height, width), default=None
            Keep only cells where ``mask`` is True (e.g. the left half of a map).
        random_state : int, RandomState or None, default=None
            Seed for ``"random"``.

        Returns
        -------
        poses : ndarray of shape (n_poses, 3)
            World ``(x, y, theta)`` with ``theta = 0``, in row-major cell order.
        """
        keep = self.free.copy()
        if self.labels is not None:
            keep &= self.labels >= 0
            if classes is not None:
                wanted = [i for i, c in enumerate(self.classes) if c in set(classes)]
                unknown = set(classes) - set(self.classes)
                if unknown:
                    raise ValueError(
                        f"classes={sorted(unknown)!r} not in the map's classes "
                        f"{list(self.classes)!r}."
                    )
                keep &= np.isin(self.labels, wanted)
        elif classes is not None:
            raise ValueError("classes needs a map with labels.")
        if mask is not None:
            mask = np.asarray(mask, dtype=bool)
            if mask.shape != self.shape:
                raise ValueError(f"mask has shape {mask.shape}, the map has {self.shape}.")
            keep &= mask
        if method == "stride":
            if not isinstance(stride, numbers.Integral) or stride < 1:
                raise ValueError(f"stride must be a positive integer, got {stride!r}.")
            sub = np.zeros_like(keep)
            sub[::stride, ::stride] = True
            rows, cols = np.nonzero(keep & sub)
        elif method == "all":
            rows, cols = np.nonzero(keep)
        elif method == "random":
            if not isinstance(n_poses, numbers.Integral) or n_poses < 1:
                raise ValueError(f"n_poses must be a positive integer, got {n_poses!r}.")
            rows, cols = np.nonzero(keep)
            rng = check_random_state(random_state)
            if n_poses < rows.size:
                pick = np.sort(rng.choice(rows.size, size=n_poses, replace=False))
                rows, cols = rows[pick], cols[pick]
        else:
            raise ValueError(
                f"method must be 'stride', 'random' or 'all', got {method!r}."
            )
        x, y = self.cell_to_world(rows, cols)
        return np.column_stack([x, y, np.zeros_like(x)])

    def labels_at(self, poses):
        """Class names of the cells under ``poses`` (None where outside/unlabelled)."""
        if self.labels is None:
            raise ValueError("this map has no labels.")
        poses = np.asarray(poses, dtype=np.float64)
        rows, cols = self.world_to_cell(poses[:, 0], poses[:, 1])
        inside = (rows >= 0) & (rows < self.shape[0]) & (cols >= 0) & (cols < self.shape[1])
        idx = np.full(len(poses), -1, dtype=np.intp)
        idx[inside] = self.labels[rows[inside], cols[inside]]
        out = np.empty(len(poses), dtype=object)
        out[idx >= 0] = self.classes[idx[idx >= 0]]
        return out

    # ------------------------------------------------------------------ scans
    def labelled_scans(self, method="stride", *, stride=10, n_poses=None, classes=None,
                       mask=None, random_state=None, n_beams=360, max_range=30.0,
                       angle_min=-np.pi, n_jobs=None):
        """Sample poses on labelled free cells and simulate their scans.

        Parameters are those of :meth:`sample_poses` and :meth:`simulate_scans`.

        Returns
        -------
        scans : LaserScans
            The simulated scans (see :meth:`simulate_scans`) with ``scans.poses`` the
            sampled poses and ``scans.labels`` (str) the class of the cell under each
            pose: ``scans`` and ``scans.labels`` are the ``X`` and ``y`` of
            :class:`~skboostrange.PlaceScanFeatures` and a classifier.

        Examples
        --------
        >>> from skboostrange.datasets import make_floor_plan
        >>> plan = make_floor_plan(n_rooms=3, random_state=0)
        >>> scans = plan.labelled_scans(stride=40, n_beams=90)
        >>> scans.shape == (len(scans.labels), 90), scans.poses.shape[1]
        (True, 3)
        """
        if self.labels is None:
            raise ValueError("labelled_scans needs a map with labels.")
        poses = self.sample_poses(method, stride=stride, n_poses=n_poses, classes=classes,
                                  mask=mask, random_state=random_state)
        scans = self.simulate_scans(poses, n_beams=n_beams, max_range=max_range,
                                    angle_min=angle_min, n_jobs=n_jobs)
        scans.labels = scans.labels.astype(str)
        return scans

    def simulate_scans(self, poses, *, n_beams=360, max_range=30.0, angle_min=-np.pi,
                       unknown_blocks=True, n_jobs=None):
        """Cast ``n_beams`` rays over 360 degrees from each pose.

        Parameters
        ----------
        poses : array-like of shape (n_poses, 2) or (n_poses, 3)
            World ``(x, y[, theta])``; beam ``k`` points at
            ``theta + angle_min + 2 pi k / n_beams``.
        n_beams : int, default=360
            Beams per scan.
        max_range : float, default=30.0
            Rays that hit nothing within ``max_range`` (or leave the map) read
            ``max_range``.
        angle_min : float, default=-pi
            Angle of the first beam relative to ``theta``.
        unknown_blocks : bool, default=True
            Whether unknown cells stop a ray like occupied ones.
        n_jobs : int, default=None
            OpenMP threads (None: all; 1: serial).

        Returns
        -------
        scans : LaserScans
            ``scans.ranges`` (n_poses, n_beams) is the distance from each pose to the
            boundary of the first blocking cell; beam ``k`` at ``angle_min + 2 pi k /
            n_beams`` in the robot frame (``angle_increment = 2 pi / n_beams``),
            ``range_max = max_range``, ``scans.poses`` the poses ``(x, y, theta)`` and,
            when the map has labels, ``scans.labels`` the class under each pose
            (:meth:`labels_at`: None outside the labelled cells). ``np.asarray(scans)``
            is the array of ranges.
        """
        from skboostrange.maps._raycast import cast_rays
        from skboostrange.scans import LaserScans

        poses = np.asarray(poses, dtype=np.float64)
        if poses.ndim != 2 or poses.shape[1] not in (2, 3):
            raise ValueError(f"poses must have shape (n, 2) or (n, 3), got {poses.shape}.")
        if poses.shape[1] == 2:
            poses = np.column_stack([poses, np.zeros(len(poses))])
        if not isinstance(n_beams, numbers.Integral) or n_beams < 1:
            raise ValueError(f"n_beams must be a positive integer, got {n_beams!r}.")
        if not max_range > 0:
            raise ValueError(f"max_range must be positive, got {max_range!r}.")
        blocked = self.occupancy != FREE if unknown_blocks else self.occupancy == OCCUPIED
        # grid rows counted from the bottom so that +y is +row
        blocked = np.ascontiguousarray(blocked[::-1], dtype=np.uint8)
        gx = (poses[:, 0] - self.origin[0]) / self.resolution
        gy = (poses[:, 1] - self.origin[1]) / self.resolution
        angles = angle_min + 2.0 * np.pi * np.arange(n_beams) / n_beams
        n_threads = 0 if n_jobs is None or n_jobs < 0 else int(n_jobs)
        ranges = cast_rays(
            blocked, np.ascontiguousarray(gx), np.ascontiguousarray(gy),
            np.ascontiguousarray(poses[:, 2]), np.ascontiguousarray(angles),
            float(max_range) / self.resolution, self.resolution, n_threads,
        )
        return LaserScans(
            ranges, angle_min=float(angle_min), angle_increment=2.0 * np.pi / n_beams,
            range_max=float(max_range), poses=poses,
            labels=None if self.labels is None else self.labels_at(poses))


def load_labelled_map(occupancy: str | PathLike[str] | None,
                      labels: str | PathLike[str] | None = None, *,
                      class_values: Mapping[int, str] | None = None,
                      resolution: float | None = None,
                      origin: Sequence[float] | None = None,
                      occupied_thresh: float | None = None,
                      free_thresh: float | None = None, negate: bool | None = None,
                      obstacle_value: int = 0) -> LabelledMap:
    """Read an occupancy grid and, optionally, a label image.

    Parameters
    ----------
    occupancy : str or path-like or None
        A map image (PNG/PGM, anything Pillow reads) or a ROS ``map_server`` YAML file
        (``image``, ``resolution``, ``origin``, ``negate``, ``occupied_thresh``,
        ``free_thresh``, ``mode``; other keys are ignored). The YAML is read with
        PyYAML's ``safe_load``; ``image`` is relative to the YAML's folder. With
        ``None`` the label image alone gives the grid: pixels equal to
        ``obstacle_value`` are occupied, every other pixel is free.
    labels : str or path-like, default=None
        A label image of the same size (8 or 16 bits, grey); pixel values are mapped
        to class names by ``class_values``. Free cells with a value outside the
        mapping have no class, and cells that are not free have none either. When
        None and the YAML has the ``labels`` field written by
        :meth:`LabelledMap.save`, that label image is read with its classes, as
        stored (labels on every cell, no obstacle rule).
    class_values : dict of int -> str, default=None
        Pixel value -> class name; the classes come in the order of the mapping's
        values. Default: the YAML's ``labels.class_values`` when present, else the
        ipa encoding ``{77: "room", 115: "corridor", 179: "doorway"}``.
    resolution : float, default=None
        Metres per pixel (finite, positive); overrides the YAML; 0.05 when neither
        gives it.
    origin : sequence of float, default=None
        Overrides the YAML's origin (2 or 3 finite values, yaw 0); ``(0, 0, 0)`` when
        neither gives it.
    occupied_thresh, free_thresh : float, default=None
        The map_server thresholds on the occupancy probability
        ``p = (255 - value) / 255`` (``value / 255`` with ``negate``; 65535 for
        16-bit images; colour pixels use the mean of their channels): occupied when
        ``p > occupied_thresh`` (default 0.65), free when ``p < free_thresh`` (default
        0.196), unknown otherwise. Both in [0, 1], ``free_thresh <= occupied_thresh``.
    negate : bool, default=None
        The map_server ``negate`` flag (default False).
    obstacle_value : int, default=0
        The label-image value of obstacles.

    Returns
    -------
    grid : LabelledMap
        The map; a cell labelled ``obstacle_value`` in the label image is occupied even
        when the occupancy image calls it free.

    Raises
    ------
    FileNotFoundError
        When an image or YAML file, or the image a YAML names, does not exist.
    ValueError
        Naming the file and the field (or the parameter): a YAML that is not valid
        YAML or has no ``image``; a ``resolution`` that is not a finite positive
        number; an ``origin`` without 2 or 3 finite numbers or with a non-zero yaw;
        thresholds outside [0, 1] or in the wrong order; a ``negate`` other than
        0/1/true/false; a ``mode`` of ``raw``; an image that is truncated, garbage,
        empty, floating-point or wider than 16 bits; a colour label image; images of
        different sizes.

    Notes
    -----
    Numbers given as strings in the YAML (``occupied_thresh: "0.65"``) are accepted
    as the numbers they spell: map_server (yaml-cpp) reads them that way, and PyYAML
    reads a number written without a dot, such as ``1e-3``, as a string. ``negate``
    accepts booleans and 0/1 (also quoted). ``mode: scale`` is read with the trinary
    rule: occupied and free cells are those of map_server, while the cells between
    the thresholds, which map_server grades, are unknown. ``mode: raw`` (pixel values
    that are occupancy percentages) is refused.

    See Also
    --------
    LabelledMap.save : Write a map in the same formats.
    skboostrange.load_ipa_map : The labelled maps of ipa_room_segmentation.

    References
    ----------
    .. [1] ROS ``map_server`` map format, https://wiki.ros.org/map_server.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from skboostrange.maps import load_labelled_map
    >>> d = tempfile.mkdtemp()
    >>> with open(os.path.join(d, "m.pgm"), "wb") as f:
    ...     _ = f.write(b"P5 4 3 255\\n" + bytes([0, 0, 0, 0, 0, 255, 255, 0, 0, 0, 0, 0]))
    >>> with open(os.path.join(d, "m.yaml"), "w") as f:
    ...     _ = f.write("image: m.pgm\\nresolution: 0.1\\norigin: [1.0, 2.0, 0.0]\\n"
    ...                 "negate: 0\\noccupied_thresh: 0.65\\nfree_thresh: 0.196\\n")
    >>> m = load_labelled_map(os.path.join(d, "m.yaml"))
    >>> m.free.sum(), m.resolution, m.origin
    (np.int64(2), 0.1, (1.0, 2.0, 0.0))
    """
    meta = {}
    image = occupancy_name = None
    if occupancy is not None:
        occupancy = Path(occupancy)
        if occupancy.suffix.lower() in (".yaml", ".yml"):
            meta = _parse_map_yaml(occupancy)
            if not meta["image"].is_file():
                raise FileNotFoundError(
                    f"{str(occupancy)!r}: field 'image' names {str(meta['image'])!r}, "
                    "which is not a file."
                )
            occupancy_name = meta["image"]
        else:
            occupancy_name = occupancy
        image = _open_image(occupancy_name)
    where = {key: f"{str(occupancy)!r}: field {key!r}" for key in meta}
    for key, value in (("resolution", resolution), ("origin", origin),
                       ("occupied_thresh", occupied_thresh), ("free_thresh", free_thresh),
                       ("negate", negate)):
        if value is not None:
            where[key] = key
    res = 0.05 if resolution is None else _number(resolution, "resolution",
                                                  positive=True, text=False)
    res = meta.get("resolution", res) if resolution is None else res
    org = (0.0, 0.0, 0.0) if origin is None else _origin(origin, "origin", text=False)
    org = meta.get("origin", org) if origin is None else org
    occ_t, free_t = (
        meta.get(key, default) if value is None else _number(value, key, unit=True,
                                                              text=False)
        for key, value, default in (("occupied_thresh", occupied_thresh, _OCCUPIED_THRESH),
                                    ("free_thresh", free_thresh, _FREE_THRESH))
    )
    neg = meta.get("negate", False) if negate is None else _flag(negate, "negate")
    if not free_t <= occ_t:
        raise ValueError(
            f"need free_thresh <= occupied_thresh, got free_thresh={free_t!r} "
            f"({where.get('free_thresh', 'default')}), occupied_thresh={occ_t!r} "
            f"({where.get('occupied_thresh', 'default')})."
        )
    if isinstance(obstacle_value, (bool, np.bool_)) or not isinstance(
            obstacle_value, numbers.Integral) or not 0 <= obstacle_value <= 65535:
        raise ValueError(f"obstacle_value must be an integer pixel value in 0..65535, got "
                         f"{obstacle_value!r}.")
    stored = labels is None and "labels" in meta
    if stored:
        labels = meta["labels"]["image"]
        if not labels.is_file():
            raise FileNotFoundError(
                f"{str(occupancy)!r}: field 'labels.image' names {str(labels)!r}, which "
                "is not a file."
            )
    label_image = None
    if labels is not None:
        label_image = _open_image(labels)
        if label_image.ndim == 3:
            rgb = label_image[..., :3]
            if (rgb != rgb[..., :1]).any():
                raise ValueError(
                    f"{str(labels)!r}: the label image has colour pixels (its channels "
                    "differ); a label image holds one grey value per class."
                )
            label_image = rgb[..., 0]
    if image is None and label_image is None:
        raise ValueError("give an occupancy image, a label image, or both.")
    if image is not None:
        maxval = 65535.0 if image.dtype == np.uint16 else 255.0
        # colour: map_server's unrounded average of the channels
        value = image[..., :3].mean(axis=2) if image.ndim == 3 else image.astype(
            np.float64)
        p = value / maxval if neg else (maxval - value) / maxval
        occ = np.full(value.shape, UNKNOWN, dtype=np.uint8)
        occ[p > occ_t] = OCCUPIED
        occ[p < free_t] = FREE
    else:
        occ = np.where(label_image == obstacle_value, OCCUPIED, FREE).astype(np.uint8)
    lab = classes = None
    if label_image is not None:
        if label_image.shape != occ.shape:
            raise ValueError(
                f"the label image {str(labels)!r} has shape {label_image.shape}, the "
                f"occupancy image {str(occupancy_name)!r} {occ.shape}."
            )
        if class_values is not None:
            mapping = _class_values(dict(class_values), "class_values")
        elif "labels" in meta:
            mapping = meta["labels"]["class_values"]
        else:
            mapping = IPA_CLASS_VALUES
        classes = list(dict.fromkeys(mapping.values()))
        lut = np.full(65536, -1, dtype=np.intp)
        for value, name in mapping.items():
            lut[int(value)] = classes.index(name)
        lab = lut[label_image.astype(np.intp)]
        if not stored:
            occ[label_image == obstacle_value] = OCCUPIED
            lab[occ != FREE] = -1
    return LabelledMap(occ, resolution=res, origin=org, labels=lab, classes=classes)
