"""Labelled occupancy grids: loading (PNG/PGM + map_server YAML), poses, simulated scans."""

import ast
import numbers
from pathlib import Path

import numpy as np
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


# --------------------------------------------------------------------------------------
# image reading
# --------------------------------------------------------------------------------------
def _read_pnm(path):
    """Read a binary or ASCII PGM/PPM (P2, P3, P5, P6) into a numpy array."""
    data = Path(path).read_bytes()
    magic = data[:2]
    if magic not in (b"P2", b"P3", b"P5", b"P6"):
        raise ValueError(f"{str(path)!r} is not a PGM/PPM file (magic {magic!r}).")
    # header: magic, width, height, maxval, separated by whitespace, '#' comments
    tokens, pos = [], 2
    while len(tokens) < 3:
        while pos < len(data) and data[pos : pos + 1].isspace():
            pos += 1
        if data[pos : pos + 1] == b"#":
            while pos < len(data) and data[pos : pos + 1] not in (b"\n", b"\r"):
                pos += 1
            continue
        start = pos
        while pos < len(data) and not data[pos : pos + 1].isspace():
            pos += 1
        tokens.append(int(data[start:pos]))
    width, height, maxval = tokens
    channels = 3 if magic in (b"P3", b"P6") else 1
    shape = (height, width, channels) if channels == 3 else (height, width)
    count = width * height * channels
    if magic in (b"P2", b"P3"):
        values = np.array(data[pos:].split()[:count], dtype=np.int64)
    else:
        pos += 1  # exactly one whitespace byte after maxval
        dtype = np.dtype(">u2") if maxval > 255 else np.dtype(np.uint8)
        values = np.frombuffer(data, dtype=dtype, count=count, offset=pos)
    if values.size != count:
        raise ValueError(f"{str(path)!r}: truncated image data.")
    values = values.reshape(shape)
    return values.astype(np.uint8 if maxval <= 255 else np.uint16)


def _write_pgm(path, image):
    image = np.ascontiguousarray(image, dtype=np.uint8)
    header = f"P5\n{image.shape[1]} {image.shape[0]}\n255\n".encode()
    Path(path).write_bytes(header + image.tobytes())


def read_image(path):
    """Read a grey-level map image (PNG, PGM, or anything pillow reads) as an array.

    PGM/PPM files are read by a small built-in reader; other formats need pillow
    (installed with matplotlib). Colour images are converted to grey by averaging the
    channels; an alpha channel is dropped.

    Parameters
    ----------
    path : str or path-like
        The image file.

    Returns
    -------
    image : ndarray of shape (height, width)
        Pixel values as stored (uint8 for 8-bit images), row 0 at the top.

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
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"path={str(path)!r} is not a file.")
    with open(path, "rb") as f:
        magic = f.read(2)
    if magic in (b"P2", b"P3", b"P5", b"P6"):
        image = _read_pnm(path)
    else:
        try:
            from PIL import Image
        except ImportError as exc:  # pragma: no cover - pillow comes with matplotlib
            raise ImportError(
                f"Reading {path.suffix} images needs pillow (pip install pillow); "
                "PGM files are read without it."
            ) from exc
        with Image.open(path) as img:
            if img.mode in ("I;16", "I;16B", "I"):
                image = np.array(img)
            else:
                image = np.array(img.convert("L") if img.mode not in ("L",) else img)
    if image.ndim == 3:
        image = image[..., :3].mean(axis=2).round().astype(np.uint8)
    return image


def _parse_map_yaml(path):
    """Parse a ROS map_server YAML file (flat ``key: value`` lines)."""
    try:  # use PyYAML when present, a small parser otherwise
        import yaml

        with open(path) as f:
            meta = yaml.safe_load(f)
    except ImportError:
        meta = {}
        for raw in Path(path).read_text().splitlines():
            line = raw.split("#", 1)[0].strip()
            if not line or ":" not in line:
                continue
            key, value = (s.strip() for s in line.split(":", 1))
            try:
                meta[key] = ast.literal_eval(value)
            except (ValueError, SyntaxError):
                meta[key] = value.strip("'\"")
    if not isinstance(meta, dict) or "image" not in meta:
        raise ValueError(f"{str(path)!r} is not a map_server YAML file (no 'image' key).")
    return meta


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
        Metres per cell.
    origin : sequence of 2 or 3 floats, default=(0, 0, 0)
        World pose of the lower-left corner; a non-zero yaw is not supported.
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

    def __init__(self, occupancy, *, resolution=0.05, origin=(0.0, 0.0, 0.0), labels=None,
                 classes=None):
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
        if not isinstance(resolution, numbers.Real) or not resolution > 0:
            raise ValueError(f"resolution must be a positive number, got {resolution!r}.")
        origin = tuple(float(v) for v in origin)
        if len(origin) == 2:
            origin = origin + (0.0,)
        if len(origin) != 3:
            raise ValueError(f"origin must have 2 or 3 values, got {origin!r}.")
        if origin[2] != 0.0:
            raise ValueError(
                f"origin yaw={origin[2]!r} is not supported; only axis-aligned maps."
            )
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
        unknown); the label image ``name_labels.pgm`` uses ``class_values`` (default:
        the ipa encoding, 0 for cells without a class). Both are read back by
        :func:`load_labelled_map`.

        Parameters
        ----------
        directory : str or path-like
            Existing folder.
        name : str
            File stem.
        class_values : dict of int -> str, default=None
            Pixel value per class; default :data:`IPA_CLASS_VALUES`.

        Returns
        -------
        yaml_path, labels_path : pathlib.Path
            The YAML file and the label image (None without labels).
        """
        directory = Path(directory)
        if not directory.is_dir():
            raise FileNotFoundError(f"directory={str(directory)!r} is not a folder.")
        grey = np.choose(self.occupancy, [254, 0, 205]).astype(np.uint8)
        _write_pgm(directory / f"{name}.pgm", grey)
        ox, oy, yaw = self.origin
        (directory / f"{name}.yaml").write_text(
            f"image: {name}.pgm\nresolution: {self.resolution!r}\n"
            f"origin: [{ox!r}, {oy!r}, {yaw!r}]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
        )
        labels_path = None
        if self.labels is not None:
            mapping = IPA_CLASS_VALUES if class_values is None else dict(class_values)
            value_of = {c: v for v, c in mapping.items()}
            missing = [c for c in self.classes if c not in value_of]
            if missing:
                raise ValueError(f"class_values has no pixel value for {missing!r}.")
            lut = np.array([value_of[c] for c in self.classes] + [0], dtype=np.uint8)
            labels_path = directory / f"{name}_labels.pgm"
            _write_pgm(labels_path, lut[self.labels])  # -1 picks the trailing 0
        return directory / f"{name}.yaml", labels_path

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


def load_labelled_map(occupancy, labels=None, *, class_values=None, resolution=None,
                      origin=None, occupied_thresh=None, free_thresh=None, negate=None,
                      obstacle_value=0):
    """Read an occupancy grid and, optionally, a label image.

    Parameters
    ----------
    occupancy : str or path-like or None
        A map image (PNG/PGM) or a ROS ``map_server`` YAML file (``image``,
        ``resolution``, ``origin``, ``negate``, ``occupied_thresh``, ``free_thresh``).
        With ``None`` the label image alone gives the grid: pixels equal to
        ``obstacle_value`` are occupied, every other pixel is free.
    labels : str or path-like, default=None
        A label image of the same size; pixel values are mapped to class names by
        ``class_values``. Free cells with a value outside the mapping have no class.
    class_values : dict of int -> str, default=None
        Pixel value -> class name; the default is the ipa encoding
        ``{77: "room", 115: "corridor", 179: "doorway"}``.
    resolution : float, default=None
        Metres per pixel; overrides the YAML; 0.05 when neither gives it.
    origin : sequence of float, default=None
        Overrides the YAML's origin; ``(0, 0, 0)`` when neither gives it.
    occupied_thresh, free_thresh : float, default=None
        The map_server thresholds on the occupancy probability
        ``p = (255 - value) / 255`` (``value / 255`` with ``negate``): occupied when
        ``p > occupied_thresh`` (default 0.65), free when ``p < free_thresh`` (default
        0.196), unknown otherwise.
    negate : bool, default=None
        The map_server ``negate`` flag (default False).
    obstacle_value : int, default=0
        The label-image value of obstacles when ``occupancy`` is None.

    Returns
    -------
    grid : LabelledMap
        The map; a cell labelled ``obstacle_value`` in the label image is occupied even
        when the occupancy image calls it free.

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
    image = None
    if occupancy is not None:
        occupancy = Path(occupancy)
        if occupancy.suffix.lower() in (".yaml", ".yml"):
            meta = _parse_map_yaml(occupancy)
            image_path = Path(meta["image"])
            if not image_path.is_absolute():
                image_path = occupancy.parent / image_path
            image = read_image(image_path)
        else:
            image = read_image(occupancy)
    res = resolution if resolution is not None else meta.get("resolution", 0.05)
    org = origin if origin is not None else meta.get("origin", (0.0, 0.0, 0.0))
    occ_t = occupied_thresh if occupied_thresh is not None else meta.get(
        "occupied_thresh", 0.65)
    free_t = free_thresh if free_thresh is not None else meta.get("free_thresh", 0.196)
    neg = negate if negate is not None else bool(meta.get("negate", 0))
    if not 0 <= free_t <= occ_t <= 1:
        raise ValueError(
            f"need 0 <= free_thresh <= occupied_thresh <= 1, got free_thresh={free_t!r}, "
            f"occupied_thresh={occ_t!r}."
        )
    label_image = None
    if labels is not None:
        label_image = read_image(labels)
    if image is None and label_image is None:
        raise ValueError("give an occupancy image, a label image, or both.")
    if image is not None:
        maxval = 65535.0 if image.dtype == np.uint16 else 255.0
        value = image.astype(np.float64)
        p = value / maxval if neg else (maxval - value) / maxval
        occ = np.full(image.shape, UNKNOWN, dtype=np.uint8)
        occ[p > occ_t] = OCCUPIED
        occ[p < free_t] = FREE
    else:
        occ = np.where(label_image == obstacle_value, OCCUPIED, FREE).astype(np.uint8)
    lab = classes = None
    if label_image is not None:
        if label_image.shape != occ.shape:
            raise ValueError(
                f"the label image has shape {label_image.shape}, the occupancy image "
                f"{occ.shape}."
            )
        mapping = IPA_CLASS_VALUES if class_values is None else dict(class_values)
        if not mapping:
            raise ValueError("class_values must map at least one pixel value to a class.")
        classes = list(dict.fromkeys(mapping.values()))
        lut = np.full(65536, -1, dtype=np.intp)
        for value, name in mapping.items():
            lut[int(value)] = classes.index(name)
        lab = lut[label_image.astype(np.intp)]
        occ = occ.copy()
        occ[label_image == obstacle_value] = OCCUPIED
        lab[occ != FREE] = -1
    return LabelledMap(occ, resolution=float(res), origin=tuple(org), labels=lab,
                       classes=classes)
