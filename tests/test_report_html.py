"""report.html: the report's markdown as one self-contained page (report/html.py) — the
figures embedded, tables as tables, nothing interpreted that the subset does not name."""

from __future__ import annotations

import base64

import matplotlib.pyplot as plt

from lbcl_mj.report.html import inline, to_html


def test_the_subset_renders_and_the_rest_is_escaped(tmp_path):
    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1])
    fig.savefig(tmp_path / "band_errors.png")
    plt.close(fig)
    md = "\n".join(
        [
            "# arm: Algorithm 1 <and> baseline",
            "",
            "Some **bold**, *italic* and `a*b*c` code; 2 < 3 & more.",
            "",
            "- **Near the data**: 0.11",
            "- over Ω: 0.80",
            "",
            "| law | near |",
            "|---|---|",
            "| Algorithm 1 | 0.11 † |",
            "",
            "![band_errors](band_errors.png)",
            "",
            "*A caption.*",
        ]
    )
    page = to_html(md, tmp_path, "t")
    assert "<h1>arm: Algorithm 1 &lt;and&gt; baseline</h1>" in page
    assert "<strong>bold</strong>" in page and "<em>italic</em>" in page
    assert "<code>a*b*c</code>" in page and "2 &lt; 3 &amp; more" in page
    assert "<ul><li><strong>Near the data</strong>: 0.11</li><li>over Ω: 0.80</li></ul>" in page
    assert "<tr><th>law</th><th>near</th></tr><tr><td>Algorithm 1</td><td>0.11 †</td></tr>" in page
    png = base64.b64encode((tmp_path / "band_errors.png").read_bytes()).decode()
    assert f'src="data:image/png;base64,{png}"' in page  # embedded: the page stands alone
    assert "<p><em>A caption.</em></p>" in page and "**" not in page
    assert inline("a * b * c") == "a * b * c"  # a lone asterisk is no emphasis


def test_compare_writes_report_html_beside_report_md(tmp_path):
    import lbcl_mj

    c = lbcl_mj.compare("arm/circular", seeds=1, workers=1, laws=["alg1"],
                        changes={"sim.duration": 4.0})  # fmt: skip
    out = c.save(tmp_path / "c", record=False)
    page = (out / "report.html").read_text(encoding="utf-8")
    assert page.count("data:image/png;base64,") == len(list(out.glob("*.png"))) == 8
    assert "<h2>Summary</h2>" in page and "<table>" in page and "![" not in page
