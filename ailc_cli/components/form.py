"""The form of a component: the equation a module offers, as a declaration that can be checked.

A component module (a plant, an actuator, a weight law: the book's or one's own) says which
form it offers with ``FORM = <a Form>``; a controller says which form it needs (its
``PLANT_FORM``, ``ACTUATOR_FORM``, ``LAW_FORM``). :meth:`Form.check` holds the module to the
form's functions (present, compiled where the loop calls them, of the right arity) and names
the file, the function and what the contract expects when it is not. A controller that takes
either of several forms declares them as a tuple (chapter 2's ``LAW_FORM``: its learning law
(3.26) or the σ-modification of its baseline).
"""

from __future__ import annotations

import functools
import inspect
from dataclasses import dataclass
from types import ModuleType


@dataclass(frozen=True)
class Form:
    """A form: ``equation`` as the book numbers it, the ``family`` it belongs to, the
    ``functions`` a module of it defines by name and number of arguments, which of them are
    ``compiled`` (``numba.njit``: called inside the closed loop), the forms it ``extends`` (a
    module of it is one of those too), ``contract``: the module whose docstring writes it
    down, and the ``optional`` functions a module may define (compiled, checked as the others
    where it does: a plant's or actuator's ``clock``)."""

    equation: str
    family: str
    functions: tuple[tuple[str, int], ...]
    compiled: tuple[str, ...]
    contract: str
    extends: tuple[Form, ...] = ()
    optional: tuple[tuple[str, int], ...] = ()

    def __str__(self) -> str:
        return self.equation

    def offers(self, needed: Form | tuple[Form, ...]) -> bool:
        """Whether a module of this form is one of form ``needed`` (or of any of them: a
        controller may take several, e.g. a learning law or a time-domain baseline)."""
        if isinstance(needed, tuple):
            return any(self.offers(form) for form in needed)
        return self == needed or any(form.offers(needed) for form in self.extends)

    def names(self) -> tuple[str, ...]:
        """The names a module of this form defines, ``FORM`` first."""
        return ("FORM", *(name for name, _ in self.functions))

    def check(self, module: ModuleType) -> None:
        """ValueError unless ``module`` defines this form's functions, compiled where they must
        be, each taking the form's number of arguments."""
        where = inspect.getsourcefile(module) or module.__name__
        missing = [name for name in self.names() if not hasattr(module, name)]
        if missing:
            raise ValueError(f"module {module.__name__!r} lacks {', '.join(missing)} (form "
                             f"{self}: see {self.contract}), in {where}")  # fmt: skip
        present = [(name, arity) for name, arity in self.optional if hasattr(module, name)]
        for name, arity in (*self.functions, *present):
            function = getattr(module, name)
            try:
                got = len(inspect.signature(getattr(function, "py_func", function)).parameters)
            except (TypeError, ValueError):  # not a function at all
                raise ValueError(f"module {module.__name__!r}: {name} must be a function of "
                                 f"{arity} arguments (see {self.contract}), in "
                                 f"{where}") from None  # fmt: skip
            if got != arity:
                raise ValueError(f"module {module.__name__!r}: {name} takes {got} arguments, "
                                 f"form {self} passes {arity} (see {self.contract}), in "
                                 f"{where}")  # fmt: skip
        compiled = (*self.compiled, *(name for name, _ in present))
        plain = [name for name in compiled if not hasattr(getattr(module, name), "py_func")]
        if plain:  # the closed loop calls it from compiled code: a plain function is not found
            raise ValueError(f"{where}: {', '.join(plain)} must be compiled: decorate "
                             f"{'it' if len(plain) == 1 else 'them'} with @njit (see "
                             f"{self.contract})")  # fmt: skip


def shown(needed: Form | tuple[Form, ...]) -> str:
    """What a controller needs, as a refusal names it: ``(3.26) or σ-modification (§2.5.2)``."""
    return " or ".join(map(str, needed)) if isinstance(needed, tuple) else str(needed)


@functools.cache
def checked_form(module: ModuleType, family: str, contract: str) -> Form:
    """:func:`form_of` the module, whose functions :meth:`Form.check` has checked: once per
    module (a process imports it once; a sweep's checks ask for it for every job)."""
    form = form_of(module, family, contract)
    form.check(module)
    return form


def form_of(module: ModuleType, family: str, contract: str) -> Form:
    """The module's ``FORM``, which must be a :class:`Form` of ``family``, one of those that
    ``contract`` (the family's module) declares (ValueError naming the module and its file)."""
    form = getattr(module, "FORM", None)
    if not isinstance(form, Form) or form.family != family:
        where = inspect.getsourcefile(module) or module.__name__
        shown = ("no FORM" if form is None else f"FORM = {form!r}" if not isinstance(form, Form)
                 else f"the {form.family} form {form}")  # fmt: skip
        article = "an" if family[0] in "aeiou" else "a"
        raise ValueError(f"module {module.__name__!r} has {shown}: {article} {family} module's "
                         f"FORM must be one of the forms {contract} declares (see "
                         f"docs/extending.md), in {where}")  # fmt: skip
    return form
