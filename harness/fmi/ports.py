"""One instance's inputs and outputs as the master's inner loop uses them: batched and cached.

A communication point reads and writes a handful of scalars per FMU. Through FMPy each one is a
call that first builds its ctypes arrays; through pythonfmu each call also crosses into Python.
That per-call cost, not the physics, was most of a step. So, per instance:

* the Real inputs the master gives are staged and sent in one ``fmi2SetReal`` when the instance is
  next read or stepped, and an input given the value it already holds is not sent again;
* the Real outputs it reads are kept until they can change: until the instance steps or is
  initialised, or an input they depend on directly takes a new value (the FMU's ModelStructure; a
  variable without declared dependencies depends on every input, an input read back only on
  itself). After a step the first read fetches all of them in one ``fmi2GetReal``; later, only the
  one asked for (inside a loop solve, one output changes at a time).

Integer and Boolean outputs (a controller's ``active`` flag) are cached the same way, each type
fetched in one call of its own getter. Nothing is approximated: an FMU's outputs at a communication
point are functions of its state, parameters and inputs, and those are the only events that change
them. Strings, and inputs of other types than Real, go through :class:`~abs_cosim.fmi.fmu.Instance`
one by one, uncached.
"""

from __future__ import annotations

import ctypes
import functools
from functools import partial

from .fmu import Instance

@functools.cache
def _reals(n: int):
    return ctypes.c_double * n


@functools.cache
def _vrs(n: int):
    return ctypes.c_uint * n


class _Discrete:
    """The Integer or Boolean outputs of one instance the master reads: fetched together when stale."""

    #: FMI type -> its getter (values come back as int, as FMPy's getBoolean and getInteger give them)
    GETTERS = {"Integer": "fmi2GetInteger", "Enumeration": "fmi2GetInteger", "Boolean": "fmi2GetBoolean"}

    def __init__(self, instance, function: str, vrs):
        self.function = function
        self.call = instance.c_function(function)
        self.vrs = _vrs(len(vrs))(*vrs)
        self.fetched = (ctypes.c_int * len(vrs))()
        self.values: list = []
        self.stale = True


class InstanceIO:
    """Staged inputs and cached outputs of one instance (see the module docstring).

    ``inputs``: the variables the master sets; ``outputs``: those it reads; ``dependencies``:
    output -> the inputs it depends on directly, or None for all of them.
    """

    def __init__(self, instance: Instance, inputs, outputs, dependencies: dict):
        self.instance = instance
        variables = instance.fmu.variables
        real_in = [n for n in dict.fromkeys(inputs) if variables[n].type == "Real"]
        real_out = [n for n in dict.fromkeys(outputs) if variables[n].type == "Real"]
        discrete: dict[str, list] = {}  # getter -> the Integer or Boolean outputs it fetches
        for n in dict.fromkeys(outputs):
            if variables[n].type in _Discrete.GETTERS and variables[n].causality != "input":
                discrete.setdefault(_Discrete.GETTERS[variables[n].type], []).append(n)
        self._in_index = {n: i for i, n in enumerate(real_in)}
        self._in_vr = [variables[n].vr for n in real_in]
        self._out_index = {n: j for j, n in enumerate(real_out)}
        self._out_vr = [variables[n].vr for n in real_out]
        self._all_out_vr = _vrs(len(real_out))(*self._out_vr)
        self._in_vr_one = [_vrs(1)(vr) for vr in self._in_vr]     # the common case: one value
        self._out_vr_one = [_vrs(1)(vr) for vr in self._out_vr]
        self._one_value = _reals(1)()
        self._batches = {}  # the inputs staged together, in order -> (their vrs, a values array)
        self._out_value = _reals(len(real_out))()

        # input index -> the output indices it can change
        def depends(output: str, on: str) -> bool:
            if variables[output].causality == "input":  # an input reads back what was set
                return output == on
            return dependencies.get(output) is None or on in dependencies[output]

        self._affects = [tuple(j for j, o in enumerate(real_out) if depends(o, name)) for name in real_in]
        groups = [(_Discrete(instance, function, [variables[n].vr for n in names]), names)
                  for function, names in discrete.items()]
        self._discrete = [group for group, _ in groups]
        # output name -> (its group, its index in the group)
        self._discrete_index = {n: (group, k) for group, names in groups for k, n in enumerate(names)}
        # input index -> the Integer and Boolean groups it can change
        self._affects_discrete = [tuple(group for group, names in groups if any(depends(n, name) for n in names))
                                  for name in real_in]
        self._everything = frozenset(range(len(real_out)))
        self._get = instance.c_function("fmi2GetReal")
        self._set = instance.c_function("fmi2SetReal")
        self._do_step = instance.c_function("fmi2DoStep")
        self._component = instance.component
        self._in_value: list = [None] * len(self._in_vr)  # changed in place only: the schedule holds them
        self._stale: set = set(self._everything)
        # one bound method each, so that the schedule names each once
        self._fetch_bound, self._set_at_bound = self._fetch, self._set_at
        self.forget()

    # ------------------------------------------------------------------ state of the cache
    def forget(self) -> None:
        """After instantiation or fmi2Reset: inputs hold unknown values, every output is stale."""
        self._in_value[:] = [None] * len(self._in_vr)
        self._pending: dict[int, float] = {}
        self.outputs_changed()

    def outputs_changed(self) -> None:
        """Every output is stale (parameters set, initialisation left, or a state restored)."""
        self._stale.update(self._everything)
        for group in self._discrete:
            group.stale = True

    # ---------------------------------------------------------------------------- access
    def reader(self, name: str):
        """A function of no arguments returning variable ``name`` (the master's hot path)."""
        j = self._out_index.get(name)
        if j is not None:
            return partial(self._get_at, j)
        if name in self._discrete_index:
            return partial(self._get_discrete, *self._discrete_index[name])
        return partial(self.get, name)

    def writer(self, name: str):
        """A function of one argument setting input ``name``."""
        i = self._in_index.get(name)
        if i is None:
            return partial(self.set, name)
        return partial(self._set_at, i)

    def _get_at(self, j: int):
        if j in self._stale:
            self._read(j)
        return self._out_value[j]

    def _set_at(self, i: int, value) -> None:
        if self._in_value[i] == value:
            return
        self._in_value[i] = value
        self._pending[i] = value
        self._stale.update(self._affects[i])
        for group in self._affects_discrete[i]:
            group.stale = True

    def _get_discrete(self, group: _Discrete, k: int):
        if group.stale:
            self._read_discrete(group)
        return group.values[k]

    def set(self, name: str, value) -> None:
        i = self._in_index.get(name)
        if i is None:
            self.instance.set(**{name: value})
            self.outputs_changed()
        else:
            self._set_at(i, value)

    def get(self, name: str):
        j = self._out_index.get(name)
        if j is not None:
            return self._get_at(j)
        if name in self._discrete_index:
            return self._get_discrete(*self._discrete_index[name])
        self.flush()
        return self.instance.get(name)

    def step(self, t: float, h: float) -> None:
        if self._pending:
            self.flush()
        inst = self.instance
        inst.time = t
        status = self._do_step(self._component, t, h, 1)
        if status > 1:
            raise inst.fail("fmi2DoStep", status)
        inst.time = t + h
        self.outputs_changed()

    # --------------------------------------------------------------------------- the calls
    def flush(self) -> None:
        """Send the staged inputs, in one call."""
        pending = self._pending
        if not pending:
            return
        n = len(pending)
        if n == 1:
            (i, value), = pending.items()
            vrs, values = self._in_vr_one[i], self._one_value
            values[0] = value
        else:  # the same few sets of inputs come together step after step: their arrays are kept
            key = tuple(pending)
            batch = self._batches.get(key)
            if batch is None:
                batch = self._batches[key] = (_vrs(n)(*[self._in_vr[i] for i in key]), _reals(n)())
            vrs, values = batch
            values[:] = list(pending.values())
        self._pending = {}
        status = self._set(self._component, vrs, n, values)
        if status > 1:
            self._in_value[:] = [None] * len(self._in_vr)  # what the FMU kept is unknown now
            raise self.instance.fail("fmi2SetReal", status)

    def _read(self, j: int) -> None:
        """Fetch output ``j``; after a step (every output stale) fetch them all, in one call."""
        if self._pending:
            self.flush()
        stale = self._stale
        if len(stale) == len(self._out_vr):
            status = self._get(self._component, self._all_out_vr, len(self._out_vr), self._out_value)
            if status <= 1:
                stale.clear()
        else:
            values = self._one_value
            status = self._get(self._component, self._out_vr_one[j], 1, values)
            self._out_value[j] = values[0]
            stale.discard(j)
        if status > 1:
            self.outputs_changed()
            raise self.instance.fail("fmi2GetReal", status)

    def _fetch(self, j: int) -> float:
        """Output ``j``, read from the FMU (the schedule calls this where it found ``j`` stale)."""
        self._read(j)
        return self._out_value[j]

    # ------------------------------------------------------------- for the generated schedule
    def inline_read(self, name: str):
        """(stale, values, fetch, j) for reading Real output ``name`` in line, as ``_get_at`` does:
        ``values[j] if j not in stale else fetch(j)``; None if this class reads another way (a subclass
        with its own ``reader``) or ``name`` is not a cached Real output."""
        j = self._out_index.get(name)
        if j is None or type(self).reader is not InstanceIO.reader or type(self)._get_at is not InstanceIO._get_at:
            return None
        return self._stale, self._out_value, self._fetch_bound, j

    def inline_write(self, name: str):
        """(held, set_at, i) for setting Real input ``name`` in line, as ``_set_at`` does:
        ``if held[i] != value: set_at(i, value)``; None as for ``inline_read``."""
        i = self._in_index.get(name)
        if i is None or type(self).writer is not InstanceIO.writer or type(self)._set_at is not InstanceIO._set_at:
            return None
        return self._in_value, self._set_at_bound, i

    def _read_discrete(self, group: _Discrete) -> None:
        """Fetch a group of Integer or Boolean outputs, in one call."""
        if self._pending:
            self.flush()
        status = group.call(self._component, group.vrs, len(group.vrs), group.fetched)
        if status > 1:
            raise self.instance.fail(group.function, status)
        group.values = list(group.fetched)
        group.stale = False
