"""Each family's kernel entry compiles only its own code (numba compiles what an entry reaches)."""

from taxi_tui.engine.rl import kernel, planning_kernel


def reached(entry) -> set[str]:
    """The compiled functions ``entry`` calls or hands on, directly or through others."""
    seen: set[str] = set()
    todo = [entry]
    while todo:
        fn = todo.pop().py_func
        for name in fn.__code__.co_names:
            found = fn.__globals__.get(name)
            if hasattr(found, "py_func") and name not in seen:
                seen.add(name)
                todo.append(found)
    return seen


def test_a_model_free_run_compiles_no_planning():
    planners = reached(planning_kernel.run_dyna_q) | reached(planning_kernel.run_sweeping)
    own = reached(kernel.run_episodes)
    assert own & planners == {"episodes", "_choose", "_start_state", "row_max"}


def test_each_planner_compiles_only_its_own_planning():
    dyna, sweeping = reached(planning_kernel.run_dyna_q), reached(planning_kernel.run_sweeping)
    assert {"_heapify", "_pop", "_queue"} <= sweeping - dyna
    assert "_dyna_q" in dyna - sweeping
    assert "_model_free" not in dyna | sweeping
