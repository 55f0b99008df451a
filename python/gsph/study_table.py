"""Markdown table of a study folder: python -m gsph.study_table taylor DIR (one run per folder)."""
import json
import sys
from pathlib import Path


def taylor_rows(root):
    rows = []
    for s_path in sorted(Path(root).glob("*/summary.json")):
        s = json.loads(s_path.read_text())
        stab = s.get("stabilize")
        stable = "yes" if s.get("stable") else f"no: {s.get('error') or 'J <= 0'}"
        rows.append(f"| {s_path.parent.name} | {s['variant']} | {'' if stab is None else stab} | "
                    f"{s.get('wall', 'wall')} | {s['particles']} | {s['steps']} | "
                    f"{s['wall_s']:.0f} | {s['particle_steps_per_s']:.3g} | "
                    f"{s.get('final_length_mm', float('nan')):.2f} | "
                    f"{s.get('foot_radius_mm', float('nan')):.2f} | "
                    f"{s.get('max_plastic_strain', float('nan')):.2f} | {stable} |")
    head = ["| run | variant | alpha | impact face | particles | steps | wall s | particle-steps/s "
            "| L_f mm | r_f mm | max eps_p | stable |", "|" + "---|" * 12]
    return head + rows


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] != "taylor":
        print(__doc__)
        return 1
    print("\n".join(taylor_rows(argv[1])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
