"""fmpy's model-description check (XML only: it never loads the binary; test_simulate does)."""

from fmpy.validation import validate_fmu


def test_model_description_is_valid(any_fmu):
    problems = validate_fmu(str(any_fmu))
    assert problems == [], f"{any_fmu.name}: {len(problems)} problem(s):\n" + "\n".join(
        f"  - {p}" for p in problems
    )
