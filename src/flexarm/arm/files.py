"""The packaged arm files' texts: the built-in paper arm, the template ``flexarm init`` writes
and the examples (:data:`EXAMPLES`).
"""

from __future__ import annotations

from importlib import resources

from ..errors import ConfigError


def default_arm_text() -> str:
    """The text of the built-in arm file (the paper's arm, assumptions marked)."""
    return resources.files("flexarm").joinpath("data/paper_arm.toml").read_text(encoding="utf-8")


#: The lines of the paper arm's file that ``flexarm init`` comments out: values the paper assumed for
#: its arm, which on another arm are derived from it instead (:data:`DERIVED_RULES`).
TEMPLATE_DERIVED = ("modal_ratio = ", "stiffness = ", "damping = ", "torque_limit = ")


def arm_template_text() -> str:
    """The arm file ``flexarm init`` writes: the paper arm's, with the values it assumed for its own
    arm (actuator limit, locked cylinder, modal damping) commented out, so that an edited copy gets
    values derived from the user's arm (and says so) rather than the paper's."""
    out, table, noted = [], "", set()
    for line in default_arm_text().splitlines():
        stripped = line.strip()
        if stripped.startswith("["):
            table = stripped.split("]")[0].strip("[")
        if table in ("damping", "cylinder", "actuator") and stripped.startswith(TEMPLATE_DERIVED):
            if table not in noted:
                out.append("# the paper arm's value(s), commented out: flexarm derives them from this arm and says "
                           "so; give yours here")
                noted.add(table)
            out.append(f"# {line}")
            continue
        out.append(line)
    return "\n".join(out) + "\n"


#: The packaged example arm files (``flexarm init --example NAME``) and what each one is.
EXAMPLES = {
    "paper": "the built-in paper arm, with every value the paper does not give (marked ASSUMED)",
    "cylinder": "the paper arm luffed by an electric cylinder (LINAK LA36 class)",
    "hydraulic": "the paper arm luffed by a hydraulic cylinder on a proportional valve",
    "chassis": "the electric cylinder's arm on a chassis that rocks at 3 Hz",
}


def example_arm_text(name: str) -> str:
    """The text of the packaged example arm file ``name`` (a key of :data:`EXAMPLES`)."""
    if name not in EXAMPLES:
        raise ConfigError("example", name, "one of " + ", ".join(EXAMPLES))
    if name == "paper":
        return default_arm_text()
    return resources.files("flexarm").joinpath(f"data/examples/{name}.toml").read_text(encoding="utf-8")
