"""One ``main()`` for every node of the walking packages.

``run_node`` initialises rclpy (optionally with the package's YAML as parameter defaults),
builds the node, spins it and always shuts down cleanly:

- Ctrl-C and SIGTERM (rclpy's signal handlers shut the context down) end it with exit code 0;
- an exception while the context is already shut down is the shutdown racing a timer or a
  publish (an RCLError "context is invalid", an invalid handle), also exit code 0;
- an error of a type the node names (a bad parameter, a port in use) is one line on stderr
  and exit code 1;
- any other exception while the context is valid is a real error and propagates.

``close(node)`` runs before ``destroy_node``, also on errors: a recorder writes its MCAP
footer there, so a bag stays readable however the node ends.
"""

import sys

import rclpy
from rclpy.executors import ExternalShutdownException

from .config_files import with_params_file


def run_node(make_node, args=None, *, name, params=None, spin=None, close=None,
             startup_errors=()):
    """Run one node until shutdown; returns the process exit code (0 or 1).

    ``make_node()`` builds the node after ``rclpy.init``; ``params`` is ``(package, file)`` of
    the YAML given as ``--params-file`` before the user's arguments (None: none);
    ``spin(node)`` replaces ``rclpy.spin``; ``close(node)`` runs before ``destroy_node``;
    ``startup_errors`` are the exception types reported as one line, ``[name] cannot start:
    ...`` (or ``stopped: ...`` once the node runs), with exit code 1; a bad parameter
    (``parameters.InvalidParameter``) always is.
    """
    from .parameters import InvalidParameter

    # A parameter of the wrong type or not finite is a start-up error of every node.
    startup_errors = tuple(startup_errors) + (InvalidParameter,)
    argv = list(sys.argv if args is None else args)
    if params is not None:
        argv = with_params_file(argv, *params)
    rclpy.init(args=argv)
    node = None
    code = 0
    try:
        node = make_node()
        (spin or rclpy.spin)(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except tuple(startup_errors) as e:
        what = "cannot start" if node is None else "stopped"
        print(f"[{name}] {what}: {e}", file=sys.stderr, flush=True)
        code = 1
    except Exception:  # noqa: BLE001 - judged by whether the context is still valid
        if rclpy.ok():
            raise
    finally:
        try:
            if node is not None:
                if close is not None:
                    close(node)
                node.destroy_node()
        finally:
            rclpy.try_shutdown()
    return code


class ParameterGroups:
    """Declares a node's parameters from its dataclass groups (``walking_common.parameters``:
    ``prefix.field``, the dataclass default) and validates every change by rebuilding them.

    ``build()`` gives the groups of the current values. On a change, ``read_only`` names are
    refused unless unchanged, the groups are rebuilt with the new values and ``apply(groups)``
    is called; a ValueError or TypeError from either (or one of ``errors``) refuses the
    change with its message as the reason. With ``apply=None`` every parameter is fixed at
    start.
    """

    def __init__(self, node, groups, apply, *, read_only=(), errors=()):
        from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult

        from . import parameters

        self._result = SetParametersResult
        self._parameters = parameters
        self.node = node
        self.groups = groups
        self.apply = apply
        self.errors = (ValueError, TypeError) + tuple(errors)
        defaults = parameters.declarations(groups)
        self.names = list(defaults)
        self.read_only = frozenset(self.names if apply is None else read_only)
        # A float parameter takes an integer too (``tracking_time: 2`` in a params file or on
        # the command line): rclpy's static typing would refuse it at declaration and end the
        # node; build() converts it and refuses any other type with the parameter's name.
        floats = ParameterDescriptor(dynamic_typing=True)
        for name, default in defaults.items():
            if isinstance(default, float):
                node.declare_parameter(name, default, floats)
            else:
                node.declare_parameter(name, default)
        node.add_on_set_parameters_callback(self._on_set)

    def values(self, changes=()):
        """Dict name -> value of every declared parameter, with ``changes`` (Parameters)."""
        values = {n: self.node.get_parameter(n).value for n in self.names}
        values.update({p.name: p.value for p in changes if p.name in values})
        return values

    def build(self, values=None):
        """Dict key -> validated group of ``values`` (the current ones by default)."""
        return self._parameters.build(self.groups, self.values() if values is None else values)

    def _on_set(self, params):
        current = self.values()
        fixed = sorted(p.name for p in params
                       if p.name in self.read_only and p.value != current.get(p.name))
        if fixed:
            return self._result(successful=False,
                                reason=f"{fixed} are fixed at start (restart the node)")
        current.update({p.name: p.value for p in params if p.name in current})
        try:
            groups = self.build(current)
            if self.apply is not None:
                self.apply(groups)
        except self.errors as exc:
            return self._result(successful=False, reason=str(exc))
        return self._result(successful=True)
