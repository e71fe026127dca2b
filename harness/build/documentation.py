"""documentation/index.html of an FMU: its README (equations, ports, parameters) and a plot of its
default experiment, in one self-contained page (no network: equations and plots are inline SVG).

The README's markdown becomes HTML with the ``markdown`` package; its TeX (``$...$``,
``$$...$$``) is typeset by matplotlib's mathtext, which knows a subset of TeX -- ``_mathtext``
maps the few commands our READMEs use that it lacks. The plot comes from simulating the built
FMU with FMPy over its default experiment, with the input ramps of ``exercise``.
"""

from __future__ import annotations

import base64
import contextlib
import html
import io
import re
from pathlib import Path

import numpy as np

from .exercise import Exercise

_DISPLAY = re.compile(r"\$\$(.+?)\$\$", re.S)
_INLINE = re.compile(r"(?<![\\$])\$([^$\n]+?)\$")


def _mathtext(tex: str) -> str:
    """TeX of our READMEs in the dialect of matplotlib's mathtext."""
    tex = " ".join(tex.split())
    tex = re.sub(r"\\text\{([^}]*)\}", lambda m: r"\mathrm{" + m.group(1).replace(" ", r"\ ") + "}", tex)
    tex = re.sub(r"\\[Bb]ig[lr]?(?![a-zA-Z])", "", tex)  # mathtext sizes delimiters itself
    tex = re.sub(r"\\le(?![a-zA-Z])", r"\\leq", tex)
    tex = re.sub(r"\\ge(?![a-zA-Z])", r"\\geq", tex)
    return tex.replace(r"\ast", "*").replace(r"\!", "")


def _svg_data_uri(svg: bytes) -> str:
    svg = re.sub(rb"<metadata>.*?</metadata>", b"", svg, flags=re.S)  # drops the date: reproducible
    return "data:image/svg+xml;base64," + base64.b64encode(svg).decode()


def equation_img(tex: str, display: bool) -> str:
    """An <img> of the typeset equation, or the TeX in <code> if mathtext cannot typeset it."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.mathtext import math_to_image

    buf = io.BytesIO()
    try:
        with matplotlib.rc_context({"svg.hashsalt": "abs-cosim", "mathtext.fontset": "dejavuserif"}):
            math_to_image(f"${_mathtext(tex)}$", buf, prop=None, format="svg")
    except (ValueError, RuntimeError):
        return f"<code>{html.escape(tex)}</code>"
    svg = buf.getvalue()
    # mathtext sets 10 pt type: scale the picture's natural size to the page's text (1 em)
    size = re.search(rb'width="([0-9.]+)pt" height="([0-9.]+)pt"', svg)
    style = f' style="width:{float(size[1]) / 10:.2f}em;height:{float(size[2]) / 10:.2f}em"' if size else ""
    cls = "display" if display else "inline"
    return f'<img class="eq {cls}"{style} alt="{html.escape(tex)}" src="{_svg_data_uri(svg)}">'


def markdown_to_html(text: str) -> str:
    """README markdown (with TeX) as an HTML fragment."""
    import markdown

    pieces: list[str] = []

    def stash(html_piece: str) -> str:
        pieces.append(html_piece)
        return f"MATHPIECE{len(pieces) - 1}X"

    text = _DISPLAY.sub(lambda m: "\n\n" + stash(f'<div class="display">{equation_img(m.group(1), True)}</div>')
                        + "\n\n", text)
    text = _INLINE.sub(lambda m: stash(equation_img(m.group(1), False)), text)
    body = markdown.markdown(text, extensions=["tables", "fenced_code"], output_format="html")
    body = re.sub(r"<p>(MATHPIECE\d+X)</p>", r"\1", body)
    return re.sub(r"MATHPIECE(\d+)X", lambda m: pieces[int(m.group(1))], body)


def braking_slip_panel(inputs: dict[str, np.ndarray], outputs: dict[str, np.ndarray],
                       R: float) -> dict[str, np.ndarray]:
    """The braking slip a car's or a controller's default experiment shows, with the controller's target:
    lambda = 1 - R omega / v of the car's outputs, or of the controller's inputs (with its own
    reference speed v_ref if it estimates one); {} for a model without both speeds (a tire has kappa)."""
    from abs_physics.slip import braking_slip_array as braking_slip

    panel = {}
    if "v" in outputs and "omega" in outputs:
        panel["λ = 1 − Rω/v"] = braking_slip(outputs["v"], outputs["omega"], R, 0.1)
    elif "omega" in inputs and ("v_ref" in outputs or "v" in inputs):
        speed = "v_ref" if "v_ref" in outputs else "v"
        panel[f"λ = 1 − Rω/{speed}"] = braking_slip(outputs.get("v_ref", inputs.get("v")),
                                                                inputs["omega"], R, 0.1)
    if panel and "slip_ref" in outputs:
        panel["slip_ref"] = outputs["slip_ref"]
    return panel


def default_experiment_plot(time: np.ndarray, inputs: dict[str, np.ndarray], outputs: dict[str, np.ndarray],
                            units: dict[str, str], title: str, fmt: str = "svg", slip: dict | None = None,
                            types: dict[str, str] | None = None) -> str | bytes:
    """SVG data URI (or the bytes of another ``fmt``): the inputs that change (top panel), the braking
    slip (``slip``, if given), and every output over time -- Integer and Boolean ones as steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    types = types or {}
    panels = ([("inputs", inputs)] if inputs else []) + ([("braking slip", slip)] if slip else []) \
        + [(name, {name: y}) for name, y in outputs.items()]
    with matplotlib.rc_context({"svg.hashsalt": "abs-cosim", "font.size": 9}):
        fig, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(7.0, 1.6 + 1.45 * len(panels)),
                                 squeeze=False)
        for ax, (label, series) in zip(axes[:, 0], panels):
            for name, y in series.items():
                kind = types.get(name, "Real")
                if kind in ("Integer", "Boolean", "Enumeration"):
                    ax.step(time, y, where="post", label=name)
                else:
                    ax.plot(time, y, label=f"{name} [{units.get(name) or '1'}]" if label == "inputs" else name)
            kind = types.get(label, "Real")
            if label in ("inputs", "braking slip"):
                ax.set_ylabel("inputs" if label == "inputs" else "braking slip [1]")
                ax.legend(loc="best", fontsize=8)
            elif kind == "Boolean":
                ax.set_ylabel(label)
                ax.set_yticks([0, 1], ["false", "true"])
                ax.set_ylim(-0.15, 1.15)
            elif kind in ("Integer", "Enumeration"):
                ax.set_ylabel(label)
                ax.yaxis.get_major_locator().set_params(integer=True)
            else:
                ax.set_ylabel(f"{label} [{units.get(label) or '1'}]")
            ax.grid(True, alpha=0.3)
        axes[-1, 0].set_xlabel("time [s]")
        fig.suptitle(title)
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, metadata={"Date": None} if fmt == "svg" else None)
        plt.close(fig)
    return _svg_data_uri(buf.getvalue()) if fmt == "svg" else buf.getvalue()


def simulate_default_experiment(fmu: Path, exercise: Exercise, outputs: list[str] | None = None,
                                start_values: dict | None = None):
    """FMPy's simulation of the FMU's default experiment with the exercise's inputs (and
    ``start_values``, if given); ``outputs`` (default: the exercise's Real outputs) are recorded."""
    import fmpy

    table = exercise.input_table() if exercise.inputs else None
    names = list(outputs) if outputs is not None else [name for name, _ in exercise.outputs]
    # FMPy prints a warning for each non-Real input the table leaves at its start value: expected here
    with contextlib.redirect_stdout(io.StringIO()):
        return fmpy.simulate_fmu(str(fmu), start_time=exercise.start_time, stop_time=exercise.stop_time,
                                 step_size=exercise.step, output_interval=exercise.step, input=table,
                                 output=names or None, start_values=dict(start_values or {}))


_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 60em; margin: 2em auto; padding: 0 1em; line-height: 1.45;
       color: #1d1d1f; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.55em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
code { background: #f5f5f5; padding: 0 0.2em; }
img.eq.inline { vertical-align: middle; }
div.display { text-align: center; margin: 0.8em 0; }
img.eq.display { max-width: 100%; }
img.plot { max-width: 100%; }
.meta td:first-child { font-weight: 600; }
"""


def index_html(md, readme: str, plot_uri: str | None, exercise: Exercise, environment: dict[str, str],
               failure: str | None = None, shown: tuple[str, ...] = (), parameters: dict | None = None) -> bytes:
    """The whole page. ``md`` is FMPy's model description of the built FMU."""
    esc = html.escape
    ramps = ", ".join(f"{r.name} from {r.start:g} at {r.slope:g}/s" for r in exercise.inputs if r.slope) or \
        "inputs held at their start values"
    meta = [("FMI", f"{md.fmiVersion} co-simulation, model identifier <code>{esc(exercise.model)}</code>"),
            ("Generated by", esc(md.generationTool or "")), ("GUID", f"<code>{esc(md.guid)}</code>"),
            ("Default experiment", f"{exercise.start_time:g} s to {exercise.stop_time:g} s, "
                                   f"step {exercise.step:g} s; {esc(ramps)}")]
    if environment.get("libpython"):
        meta.append(("Runs in", "any FMI 2.0 importer on Linux x86-64. A host that runs Python (FMPy, "
                                "libcosimpy) uses its own interpreter, with numpy; any other host starts "
                                f"<code>{esc(environment['executable'])}</code> (Python "
                                f"{esc(environment.get('version', ''))}), which must exist on the machine. "
                                "To retarget, rebuild: <code>python build_fmu.py --force</code> in the "
                                "environment you want."))
    rows = "\n".join(f"<tr><td>{k}</td><td>{v}</td></tr>" for k, v in meta)
    shown_value = lambda v: ("true" if v else "false") if isinstance(v, bool) else f'"{v}"' if isinstance(v, str) \
        else f"{v:g}"
    given = ("; " + ", ".join(f"{k} = {shown_value(v)}" for k, v in parameters.items())
             + " (set for this plot; not the defaults)") if parameters else ""
    plot = (f'<h2>Default experiment</h2>\n<p>Simulated with FMPy when the FMU was built; {esc(ramps + given)}.</p>\n'
            f'<img class="plot" alt="{esc("default experiment: " + ", ".join(shown)) if shown else "default experiment"}" '
            f'src="{plot_uri}">') if plot_uri else \
        f'<h2>Default experiment</h2>\n<p><strong>The default experiment failed:</strong> {esc(failure or "")}</p>'

    page = f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{esc(exercise.model)}</title>
<style>{_STYLE}</style>
</head>
<body>
<table class="meta">
{rows}
</table>
{markdown_to_html(readme)}
{plot}
</body>
</html>
"""
    return page.encode()
