"""The planners and controllers a scenario can choose, each kind's fields a typed model.

A scenario's ``planner:`` and ``controller:`` sections are mappings with a ``kind`` (default
``tension-balance`` and ``smc``) and that kind's fields:

=================== ===========================================================================
planner kind        what it flies
=================== ===========================================================================
tension-balance     the paper's planner, F1 + F2 (:mod:`tetherlift.plan.planner`); the fields
                    of :class:`~tetherlift.plan.gains.PlannerGains`
position-only       the same without F1 (J2 alone: the paper's own ablation); the same fields
                    but those of tension sharing
fixed-formation     a rigid formation whose centroid flies an obstacle-avoiding route
                    (:mod:`tetherlift.plan.fixed`)
decentralized       every UAV its own planner on a communication graph with delays and
                    losses, the average tension agreed by consensus
                    (:mod:`tetherlift.plan.decentralized`); its own fields and the
                    tension-balance ones
=================== ===========================================================================

=================== ===========================================================================
controller kind     what it flies
=================== ===========================================================================
smc                 the paper's observer (15) and sliding-mode laws (18), (20)
                    (:mod:`tetherlift.control.stack`); the fields of
                    :class:`~tetherlift.control.gains.ControlGains`
geometric           a geometric SE(3) tracking controller (Lee, Leok, McClamroch) with the
                    same observer and tension feed-forward (:mod:`tetherlift.control.geometric`)
=================== ===========================================================================

A user's :class:`~tetherlift.plugins.Planner` (or :class:`~tetherlift.plugins.Controller`)
class is called as ``ClassName(context, **fields)``, its fields validated by the class's
``Config`` pydantic model when it has one (and empty when it has none). It is named in one
of two ways:

* by the name an installed package registers for it, as the shipped kinds are registered:
  an entry point in the group ``tetherlift.planners`` (or ``tetherlift.controllers``) whose
  value is the class, ``my-planner = "my_package.planners:MyPlanner"``. An installed
  package is code its user chose to install: it needs no permission;
* by ``kind: "package.module:ClassName"``: code that a scenario file names. It is imported
  only when the user allows code (``--allow-code``, ``TETHERLIFT_ALLOW_CODE=1``, or
  ``allow_code=True`` from Python), from the import path and the scenario file's own
  folder, never from the current directory; anything but a class is refused
  (:mod:`tetherlift.scenarios.plugin_code`).

A wrong field names itself: ``planner.c: Input should be a valid number``.
"""

from __future__ import annotations

import dataclasses
import functools
import re
import types
import typing
from importlib.metadata import entry_points
from typing import Annotated, Any, Literal, Union

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    PrivateAttr,
    Strict,
    Tag,
    ValidationError,
    create_model,
    field_validator,
    model_validator,
)

from tetherlift.control.gains import ControlGains
from tetherlift.control.geometric import GeometricController, GeometricGains
from tetherlift.control.stack import FlightStack
from tetherlift.errors import ConfigError
from tetherlift.plan.decentralized import DecentralizedPlanner
from tetherlift.plan.fixed import FixedFormationPlanner
from tetherlift.plan.gains import PlannerGains
from tetherlift.plan.planner import FormationPlanner
from tetherlift.scenarios.plugin_code import load_plugin

LIMIT = 1e6  # the largest magnitude a gain or a length may take (as in scenario files)
Finite = Annotated[float, Strict(), Field(ge=-LIMIT, le=LIMIT, allow_inf_nan=False)]
StrictInt = Annotated[int, Strict(), Field(ge=-(2**31), lt=2**31)]
StrictBool = Annotated[bool, Strict()]
KIND_PATTERN = r"^[A-Za-z_][\w.-]*(:[A-Za-z_][\w.]*)?$"  # a registered name, or module:Class
PLANNER_GROUP, CONTROLLER_GROUP = "tetherlift.planners", "tetherlift.controllers"
LEVEL_FIELDS = ("keep_level", "level_tolerance_m", "level_time_s")  # the team-wide planner's alone
SHARING_FIELDS = ("tension_sharing_sign", "share_speed_m_s", "share_gain_m_s", "share_scale")


class _Kind(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    @model_validator(mode="after")
    def _gains_hold(self):
        """The checks of the gains' own dataclass (ranges that depend on one another), at
        validation time, so that a wrong value names its field before anything is built."""
        gains = getattr(self, "gains", None)
        if gains is not None:
            try:
                gains()
            except ConfigError as err:
                raise ValueError(str(err)) from None
        return self


def _finite(hint):
    """``hint`` made strict: every float finite and bounded, every int an int and every bool
    a bool (a boolean is not a number, "yes" is not true)."""
    if hint is float:
        return Finite
    if hint is int:
        return StrictInt
    if hint is bool:
        return StrictBool
    origin = typing.get_origin(hint)
    if origin in (Union, types.UnionType):
        return Union[tuple(_finite(a) for a in typing.get_args(hint))]  # noqa: UP007
    if origin is tuple:
        return tuple[tuple(_finite(a) for a in typing.get_args(hint))]
    return hint


def _fields_of(dataclass, exclude=()) -> dict[str, tuple[Any, Any]]:
    """The pydantic fields of a gains dataclass: its type hints (floats finite), defaults."""
    hints = typing.get_type_hints(dataclass)
    return {
        f.name: (_finite(hints[f.name]), f.default)
        for f in dataclasses.fields(dataclass)
        if f.name not in exclude
    }


def _values(spec: BaseModel) -> dict:
    return {k: v for k, v in spec.model_dump().items() if k != "kind"}


class _PlannerGainsKind(_Kind):
    def gains(self) -> PlannerGains:
        """The :class:`PlannerGains` this spec flies."""
        return PlannerGains(**_values(self))

    def build(self, context) -> FormationPlanner:
        """The planner, from a :class:`~tetherlift.plugins.PlannerContext`."""
        return FormationPlanner.from_context(context, self.gains())


TensionBalanceSpec = create_model(
    "TensionBalanceSpec",
    __base__=_PlannerGainsKind,
    __doc__="The paper's planner: tension sharing F1 and formation-transport F2.",
    kind=(Literal["tension-balance"], "tension-balance"),
    **_fields_of(PlannerGains),
)


class _PositionOnlyBase(_PlannerGainsKind):
    def gains(self) -> PlannerGains:
        """The tension-balance gains with F1 switched off (``share_scale = 0``)."""
        return PlannerGains(**_values(self), share_scale=0.0)


PositionOnlySpec = create_model(
    "PositionOnlySpec",
    __base__=_PositionOnlyBase,
    __doc__="The paper's planner without F1: formation and transport (J2) alone.",
    kind=(Literal["position-only"], ...),
    **_fields_of(PlannerGains, exclude=SHARING_FIELDS),
)

PositiveOrNone = Annotated[float, Strict(), Field(gt=0.0, le=LIMIT, allow_inf_nan=False)] | None


class FixedFormationSpec(_Kind):
    """A rigid formation whose centroid flies an obstacle-avoiding route."""

    kind: Literal["fixed-formation"]
    approach_speed_m_s: PositiveOrNone = None
    max_accel_m_s2: PositiveOrNone = None
    target_knee_m: PositiveOrNone = None
    waypoint_radius_m: PositiveOrNone = None
    replan_period_s: PositiveOrNone = None

    def build(self, context) -> FixedFormationPlanner:
        """The planner, from a :class:`~tetherlift.plugins.PlannerContext`."""
        return FixedFormationPlanner(context, **_values(self))


class _DecentralizedBase(_Kind):
    def gains(self) -> PlannerGains:
        """The :class:`PlannerGains` of every UAV's law."""
        values = _values(self)
        return PlannerGains(**{k: v for k, v in values.items() if k not in DECENTRALIZED_FIELDS})

    def build(self, context) -> DecentralizedPlanner:
        """The planner, from a :class:`~tetherlift.plugins.PlannerContext`."""
        values = _values(self)
        own = {name: values[name] for name in DECENTRALIZED_FIELDS}
        return DecentralizedPlanner(context, **own, gains=self.gains())


DECENTRALIZED_FIELDS = {
    "graph": (Literal["ring", "k-nearest"], "ring"),
    "k": (Annotated[int, Strict(), Field(ge=1, le=64)], 2),
    "period_s": (Annotated[float, Strict(), Field(gt=0.0, le=10.0, allow_inf_nan=False)], 0.02),
    "delay_s": (Annotated[float, Strict(), Field(ge=0.0, le=10.0, allow_inf_nan=False)], 0.0),
    "drop_rate": (Annotated[float, Strict(), Field(ge=0.0, lt=1.0)], 0.0),
    "seed": (Annotated[int, Strict(), Field(ge=0, lt=2**31)], 0),
    "consensus": (Literal["gossip", "dynamic"], "gossip"),
    "consensus_gain": (PositiveOrNone, None),
}

DecentralizedSpec = create_model(
    "DecentralizedSpec",
    __base__=_DecentralizedBase,
    __doc__="Every UAV its own planner: neighbours' messages, average tension by consensus.",
    kind=(Literal["decentralized"], ...),
    **DECENTRALIZED_FIELDS,
    **_fields_of(PlannerGains, exclude=LEVEL_FIELDS),
)


class _SmcBase(_Kind):
    def gains(self) -> ControlGains:
        """The :class:`ControlGains` this spec flies."""
        return ControlGains(**_values(self))

    def build(self, context) -> FlightStack:
        """The controller, from a :class:`~tetherlift.plugins.ControllerContext`."""
        return FlightStack.from_context(context, self.gains())


SmcSpec = create_model(
    "SmcSpec",
    __base__=_SmcBase,
    __doc__="The paper's tension observer and sliding-mode position and attitude laws.",
    kind=(Literal["smc"], "smc"),
    **_fields_of(ControlGains),
)


class _GeometricBase(_Kind):
    def gains(self) -> GeometricGains:
        """The :class:`GeometricGains` this spec flies."""
        return GeometricGains(**_values(self))

    def build(self, context) -> GeometricController:
        """The controller, from a :class:`~tetherlift.plugins.ControllerContext`."""
        return GeometricController(context, self.gains())


GeometricSpec = create_model(
    "GeometricSpec",
    __base__=_GeometricBase,
    __doc__="A geometric SE(3) tracking controller with the tension observer's feed-forward.",
    kind=(Literal["geometric"], ...),
    **_fields_of(GeometricGains),
)


PLANNER_KINDS = {
    "tension-balance": TensionBalanceSpec,
    "position-only": PositionOnlySpec,
    "fixed-formation": FixedFormationSpec,
    "decentralized": DecentralizedSpec,
}
CONTROLLER_KINDS = {"smc": SmcSpec, "geometric": GeometricSpec}


def _not_shipped_pattern() -> str:
    """KIND_PATTERN, but for the shipped kinds' names (a JSON Schema regex: lookahead)."""
    shipped = "|".join(re.escape(k) for k in [*PLANNER_KINDS, *CONTROLLER_KINDS])
    return f"^(?!(?:{shipped})$){KIND_PATTERN[1:]}"


@functools.cache
def registered_plugins(group: str) -> dict[str, type]:
    """The plug-in classes installed packages register in the entry-point ``group`` (the
    shipped kinds, registered there too, are not among them: they are typed specs)."""
    shipped = PLANNER_KINDS if group == PLANNER_GROUP else CONTROLLER_KINDS
    found = {}
    for point in entry_points(group=group):
        if point.name in shipped:
            continue
        try:
            target = point.load()
        except Exception as err:  # an installed package's import: any failure is reported
            raise ConfigError(f"{group}: entry point {point.name!r} cannot load: {err}") from None
        if isinstance(target, type):
            found[point.name] = target
    return found


class PluginSpec(BaseModel):
    """A user's class, by a registered kind's name or ``kind: "package.module:ClassName"``,
    with its own fields."""

    model_config = ConfigDict(extra="allow", frozen=True)

    # the schema's pattern leaves out the shipped names (their own specs hold their fields)
    kind: Annotated[str, Field(json_schema_extra={"pattern": _not_shipped_pattern()})]
    _class: type | None = PrivateAttr(default=None)

    @field_validator("kind")
    @classmethod
    def _kind_form(cls, kind: str) -> str:
        if not re.fullmatch(KIND_PATTERN, kind):
            raise ValueError(f"{kind!r} is neither a kind's name nor 'package.module:ClassName'")
        return kind

    def plugin_class(self) -> type:
        """The class this spec names (resolved once, at validation)."""
        if self._class is None:
            self._class = self._resolve()
        return self._class

    def _resolve(self) -> type:
        for group in (PLANNER_GROUP, CONTROLLER_GROUP):
            registered = registered_plugins(group)
            if self.kind in registered:
                return registered[self.kind]
        if ":" not in self.kind:
            known = [*PLANNER_KINDS, *CONTROLLER_KINDS]
            known += [*registered_plugins(PLANNER_GROUP), *registered_plugins(CONTROLLER_GROUP)]
            raise ValueError(
                f"unknown kind {self.kind!r} (known: {', '.join(known)}; or a class of your "
                "own, 'package.module:ClassName', with --allow-code)"
            )
        return load_plugin(self.kind)

    @model_validator(mode="after")
    def _check_fields(self) -> PluginSpec:
        cls = self.plugin_class()
        config = getattr(cls, "Config", None)
        extra = dict(self.model_extra or {})
        if config is None:
            if extra:
                raise ValueError(
                    f"{sorted(extra)[0]}: unknown field ({self.kind} takes no fields: give it "
                    "a pydantic Config model to have some)"
                )
            return self
        unknown = sorted(set(extra) - set(config.model_fields))
        if unknown:
            known = ", ".join(sorted(config.model_fields))
            raise ValueError(f"{unknown[0]}: unknown field (known: {known})")
        try:
            config.model_validate(extra)
        except ValidationError as err:
            first = err.errors()[0]
            where = ".".join(str(p) for p in first["loc"])
            raise ValueError(f"{where}: {first['msg']}") from None
        return self

    def options(self) -> dict:
        """The user's fields, validated by the class's ``Config`` when it has one."""
        extra = dict(self.model_extra or {})
        config = getattr(self.plugin_class(), "Config", None)
        return extra if config is None else config.model_validate(extra).model_dump()

    def build(self, context):
        """An instance of the user's class: ``ClassName(context, **fields)``."""
        return self.plugin_class()(context, **self.options())


PLUGIN_TAG = "plugin"


def _tagger(default: str, kinds: dict):
    def tag(value) -> str | None:
        if isinstance(value, dict):
            kind = value.get("kind", default)
        else:
            kind = getattr(value, "kind", None)
        if not isinstance(kind, str):
            return None  # not a mapping with a kind: pydantic names the field
        return kind if kind in kinds else PLUGIN_TAG

    return tag


def _choice(default: str, kinds: dict):
    members = [Annotated[model, Tag(name)] for name, model in kinds.items()]
    members.append(Annotated[PluginSpec, Tag(PLUGIN_TAG)])
    return Annotated[Union[tuple(members)], Discriminator(_tagger(default, kinds))]  # noqa: UP007


PlannerSpec = _choice("tension-balance", PLANNER_KINDS)
ControllerSpec = _choice("smc", CONTROLLER_KINDS)
KIND_TAGS = frozenset([*PLANNER_KINDS, *CONTROLLER_KINDS, PLUGIN_TAG])


def build_or_config_error(spec, context, section: str):
    """``spec.build(context)``, a failure in the user's class reported as one ConfigError."""
    try:
        return spec.build(context)
    except ConfigError:
        raise
    except Exception as err:  # a user's class: any failure is a configuration error
        raise ConfigError(f"{section}: {spec.kind} could not be built: {err}") from None
