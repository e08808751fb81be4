"""Read what is left of a damaged ROS bag that rosbags cannot open.

ROS1: the bag's index sits at its end, so a cut bag has none; its records are read in
file order instead (chunks decompressed as far as their data goes) until the first
record that is cut or does not parse. ROS2 sqlite3: a cut database is padded with empty
pages up to the size its header declares, so that SQLite reads every row stored before
the cut, in insertion order, until the first damaged page.

Neither holds the bag in memory: a ROS1 bag is mapped (mmap) and its recovered messages
are views of the mapping (or of their decompressed chunk), copied one at a time when
read; of a ROS2 database only each message's row id is kept, and its data fetched when
read. A cut bag of gigabytes of camera images costs the page cache, not twice its size
in the process.
"""

import bz2
import mmap
import shutil
import sqlite3
import struct
import tempfile
import weakref
from pathlib import Path
from types import SimpleNamespace

__all__ = ["ROS1_MAGIC", "bag_file_kind", "recover"]

#: The first line of every ROS1 bag (format 2.0).
ROS1_MAGIC = b"#ROSBAG V2.0\n"
#: The first bytes of the two ROS2 storage files: an SQLite database (.db3) and MCAP.
SQLITE_MAGIC = b"SQLite format 3\0"
MCAP_MAGIC = b"\x89MCAP0\r\n"


def bag_file_kind(path):
    """``"ros1"``, ``"sqlite"`` or ``"mcap"`` by the file's first bytes; None for
    anything else (an empty file included)."""
    with open(path, "rb") as fh:
        head = fh.read(max(map(len, (ROS1_MAGIC, SQLITE_MAGIC, MCAP_MAGIC))))
    for kind, magic in (("ros1", ROS1_MAGIC), ("sqlite", SQLITE_MAGIC),
                        ("mcap", MCAP_MAGIC)):
        if head.startswith(magic):
            return kind
    return None


class _Damage(Exception):
    pass


class Recovered:
    """The part of AnyReader's interface the readers use, over recovered messages.

    ``messages`` holds ``(conn, bag time ns, key)`` in file order; ``read(key)`` gives
    a message's bytes when it is read (a view copied, a database row fetched) and
    ``release()`` empties ``messages`` and frees what the keys point into (the bag's
    mapping, the databases), at :meth:`close` or when the reader is collected.
    """

    def __init__(self, is2, conns, messages, damage, release, read=bytes):
        from rosbags.typesys import Stores, get_typestore

        self.is2 = is2
        self.connections = conns
        self._messages = messages
        self._read = read
        self._release = weakref.finalize(self, release)
        self.damage = damage
        self.recovered = True
        store = get_typestore(Stores.ROS2_HUMBLE if is2 else Stores.ROS1_NOETIC)
        self._deser = store.deserialize_cdr if is2 else store.deserialize_ros1

    def messages(self, connections=()):
        ids = {id(c) for c in connections} if connections else None
        for conn, t, key in self._messages:
            if ids is None or id(conn) in ids:
                yield conn, t, self._read(key)

    def deserialize(self, raw, msgtype):
        return self._deser(raw, msgtype)

    def close(self):
        self._release()  # once: a finalizer runs at most once


def _fields(buf):
    """A ROS1 record header: length-prefixed ``name=value`` fields."""
    out, pos = {}, 0
    while pos < len(buf):
        if pos + 4 > len(buf):
            raise _Damage("header field cut")
        (size,) = struct.unpack_from("<I", buf, pos)
        pos += 4
        if pos + size > len(buf):
            raise _Damage("header field longer than its header")
        name, sep, value = bytes(buf[pos:pos + size]).partition(b"=")
        if not sep:
            raise _Damage("header field without '='")
        out[name.decode("utf-8", "replace")] = value
        pos += size
    return out


def _records(buf, pos=0):
    """(fields, data) of the records in ``buf`` from ``pos``; _Damage where one is cut."""
    while pos < len(buf):
        if pos + 4 > len(buf):
            raise _Damage(f"record cut at byte {pos}")
        (hlen,) = struct.unpack_from("<I", buf, pos)
        if pos + 8 + hlen > len(buf):
            raise _Damage(f"record header cut at byte {pos}")
        fields = _fields(memoryview(buf)[pos + 4:pos + 4 + hlen])
        (dlen,) = struct.unpack_from("<I", buf, pos + 4 + hlen)
        start = pos + 8 + hlen
        yield fields, start, dlen
        pos = start + dlen


def _decompress(kind, data):
    """As much of a chunk's data as decompresses (a cut stream gives its start)."""
    if kind == "none":
        return data
    if kind == "bz2":
        return bz2.BZ2Decompressor().decompress(data)
    if kind == "lz4":
        import lz4.frame

        return lz4.frame.LZ4FrameDecompressor().decompress(data)
    raise _Damage(f"unknown chunk compression {kind!r}")


def _recover_ros1(path):
    from rosbags.typesys.msg import normalize_msgtype

    if bag_file_kind(path) != "ros1":  # nor can an empty file be mapped
        raise ValueError("no ROS1 bag v2.0 magic line")
    with open(path, "rb") as fh:
        mapping = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
    data = memoryview(mapping)
    conns, messages, damage = {}, [], None

    def take(buf, pos, inside, where=""):
        for fields, start, dlen in _records(buf, pos):
            op = fields.get("op", b"\0")[:1]
            cut = start + dlen > len(buf)
            body = buf[start:start + dlen]
            if op == b"\x07":  # connection
                cid = struct.unpack("<I", fields["conn"])[0]
                if cid not in conns and not cut:
                    info = _fields(memoryview(body))
                    conns[cid] = SimpleNamespace(
                        id=cid, topic=fields["topic"].decode("utf-8", "replace"),
                        msgtype=normalize_msgtype(info["type"].decode()), msgcount=0)
            elif op == b"\x02" and not cut:  # message data
                cid = struct.unpack("<I", fields["conn"])[0]
                sec, nsec = struct.unpack("<II", fields["time"])
                if cid in conns:
                    conns[cid].msgcount += 1
                    messages.append((conns[cid], sec * 10**9 + nsec, body))
            elif op == b"\x05" and not inside:  # chunk: its records, as far as they go
                take(memoryview(_decompress(fields["compression"].decode(), body)), 0,
                     True, f" of the chunk at byte {start}")
            if cut:
                raise _Damage(f"the record at byte {start}{where} is cut")

    try:
        take(data, len(ROS1_MAGIC), False)
    except (_Damage, KeyError, struct.error, ValueError, OSError, EOFError) as exc:
        damage = f"at a record that is cut or does not parse ({type(exc).__name__}: {exc})"
    if not messages:
        raise ValueError(f"no message could be recovered ({damage})")

    def release():
        messages.clear()
        data.release()
        try:
            mapping.close()
        except BufferError:  # a view still held by a caller: closed when freed
            pass

    return Recovered(False, list(conns.values()), messages, damage, release)


def _padded(db, tmp):
    """The database, padded with zero bytes to the page count its header declares."""
    with open(db, "rb") as fh:
        head = fh.read(100)
    if not head.startswith(SQLITE_MAGIC):
        raise ValueError(f"{db.name} is not an SQLite database")
    psz = struct.unpack(">H", head[16:18])[0]
    psz = 65536 if psz == 1 else psz
    pages = struct.unpack(">I", head[28:32])[0]
    size = db.stat().st_size
    if pages * psz <= size:
        return db
    out = Path(tmp) / db.name
    shutil.copyfile(db, out)
    with open(out, "r+b") as fh:
        fh.truncate(pages * psz)
    return out


def _recover_ros2(path):
    files = sorted(Path(path).glob("*.db3"))
    if not files:
        raise ValueError("no sqlite3 (.db3) file in the bag folder")
    conns, messages, damage, opened = {}, [], None, []
    # the padded copies and the connections stay until the reader is closed: a
    # message's data is fetched when it is read, so that a bag of camera images
    # does not sit in memory for the sake of its scans
    tmp = tempfile.mkdtemp(prefix="skboostrange-recover-")

    def release():
        messages.clear()
        for con in opened:
            con.close()
        shutil.rmtree(tmp, ignore_errors=True)

    def read(key):
        con, rowid = key
        return bytes(con.execute("SELECT data FROM messages WHERE id = ?",
                                 (rowid,)).fetchone()[0])

    try:
        for db in files:
            padded = _padded(db, tmp)
            # read-only: a stream may read its messages from another thread
            con = sqlite3.connect(f"file:{padded}?immutable=1", uri=True,
                                  check_same_thread=False)
            opened.append(con)
            try:
                for tid, name, typ in con.execute("SELECT id, name, type FROM topics"):
                    conns.setdefault((db, tid), SimpleNamespace(
                        id=tid, topic=name, msgtype=typ, msgcount=0))
                # row by row in insertion order, up to the first row that is not
                # there (ids count up from 1): a table scan would stop at the first
                # damaged page even where later rows sit in earlier pages
                rowid = 0
                while True:
                    rowid += 1
                    row = con.execute("SELECT topic_id, timestamp FROM messages "
                                      "WHERE id = ?", (rowid,)).fetchone()
                    if row is None:
                        break
                    c = conns.get((db, row[0]))
                    if c is not None:
                        c.msgcount += 1
                        messages.append((c, int(row[1]), (con, rowid)))
                if padded is not db:
                    damage = (f"in {db.name}, cut at byte {db.stat().st_size} (message "
                              f"{rowid} is the first one missing)")
                    break
            except sqlite3.DatabaseError as exc:
                damage = f"in {db.name} ({type(exc).__name__}: {exc})"
                break
        if not messages:
            raise ValueError(f"no message could be recovered ({damage})")
    except BaseException:
        release()
        raise
    return Recovered(True, list(conns.values()), messages, damage, release, read)


def recover(path):
    """A Recovered reader of what is readable in the bag at ``path``."""
    path = Path(path)
    return _recover_ros2(path) if path.is_dir() else _recover_ros1(path)
