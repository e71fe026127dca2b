"""The envelope our FMU binaries wrap a serialized FMU state in, for code that looks inside one.

``fmi2SerializeFMUstate`` of an abs-cosim FMU returns (fmu_src/abs_fmu/shim/fmu_states.c)::

    "ABSFMUS1" | GUID (38 B) | sm_state u32 | t_next f64 | stop f64 | n u64 | model state (n B) | CRC-32 u32

all little-endian, the CRC-32 (zlib's) over everything before it. The model state is the slave's JSON.
Importers need none of this; tests that edit a state do: :func:`model_state` takes the JSON out,
:func:`with_model_state` puts an edited one back (a new CRC), so the FMU checks what the test meant.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass

MAGIC = b"ABSFMUS1"
_HEADER = struct.Struct("<8s38sIddQ")
_CRC = struct.Struct("<I")


class NotAnEnvelope(ValueError):
    """The bytes are not a serialized state of an abs-cosim FMU."""


@dataclass(frozen=True)
class Envelope:
    guid: str
    sm_state: int
    t_next: float
    stop: float
    model_state: bytes

    def to_bytes(self) -> bytes:
        head = _HEADER.pack(MAGIC, self.guid.encode("ascii"), self.sm_state, self.t_next, self.stop,
                            len(self.model_state)) + self.model_state
        return head + _CRC.pack(zlib.crc32(head))


def parse(serialized: bytes) -> Envelope:
    """The envelope's fields; :class:`NotAnEnvelope` for bytes the FMU would refuse."""
    data = bytes(serialized)
    if len(data) < _HEADER.size + _CRC.size or not data.startswith(MAGIC):
        raise NotAnEnvelope(f"{len(data)} bytes that do not start with {MAGIC!r}")
    _, guid, sm_state, t_next, stop, n = _HEADER.unpack_from(data)
    if n != len(data) - _HEADER.size - _CRC.size:
        raise NotAnEnvelope(f"the envelope says {n} bytes of model state, {len(data) - _HEADER.size - _CRC.size} given")
    (crc,) = _CRC.unpack_from(data, len(data) - _CRC.size)
    if crc != zlib.crc32(data[:-_CRC.size]):
        raise NotAnEnvelope("CRC-32 mismatch")
    return Envelope(guid.decode("ascii"), sm_state, t_next, stop, data[_HEADER.size:-_CRC.size])


def model_state(serialized: bytes) -> bytes:
    """The model's own serialized state (the slave's JSON) inside ``serialized``."""
    return parse(serialized).model_state


def with_model_state(serialized: bytes, state: bytes, guid: str | None = None) -> bytes:
    """``serialized`` with its model state replaced by ``state`` (and its GUID by ``guid``, if given)."""
    env = parse(serialized)
    return Envelope(guid or env.guid, env.sm_state, env.t_next, env.stop, bytes(state)).to_bytes()
