//! Interactive 3-D pages of `cannula view` (and `cannula reproduce`): one self-contained HTML
//! file per input, drawn by plotly.js.
//!
//! The figure (traces, layout, animation frames) is built with the `plotly` crate's typed API
//! and written into the page as JSON; plotly.js itself is embedded from the crate (its
//! `plotly_embed_js` feature), so the page needs no network and no server. The numbers the
//! page states are also embedded, unrounded and in SI units, as
//! `<script type="application/json" id="cannula-data">`, for scripts and tests.
//!
//! - [`deployment`]: every shape of a deployment, animated, with the tip's path, the current
//!   shape coloured by its deviation from the earlier ones and the worst pair of eq. 14;
//! - [`configuration`]: one solved shape, each tube's part in its own colour.

pub mod configuration;
pub mod deployment;
mod scene;

use std::sync::OnceLock;

use plotly::Plot;
use serde_json::Value;

/// The element id of the embedded data.
pub const DATA_ID: &str = "cannula-data";

/// The first line of the plotly.js bundle the crate embeds.
const PLOTLY_BANNER: &str = "plotly.js v";

/// A page: its title, the figure and the data it states.
pub struct Page {
    /// The page's title (the browser tab).
    pub title: String,
    /// The figure.
    pub plot: Plot,
    /// The numbers the page shows, unrounded (SI units), embedded as JSON.
    pub data: Value,
}

/// JSON text safe inside a `<script>` element: `<` is written as its escape `\u003c` (it can
/// only occur inside strings), so no `</script>` or `<!--` can end the element early.
fn script_json(value: &Value) -> String {
    script_text(&serde_json::to_string(value).expect("JSON of finite numbers"))
}

/// [`script_json`] of JSON text.
fn script_text(json: &str) -> String {
    json.replace('<', "\\u003c")
}

/// HTML text with `&`, `<`, `>` and `"` escaped (for the page's own elements).
fn escape_html(text: &str) -> String {
    escape_plotly(text).replace('"', "&quot;")
}

/// Text for plotly's labels (which read a few HTML tags and the entities `&amp;`, `&lt;`,
/// `&gt;`): `&`, `<` and `>` escaped.
pub fn escape_plotly(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The `<script>` element holding plotly.js, as the `plotly` crate embeds it. The crate
/// embeds MathJax after it, which the pages do not use (no LaTeX in their text): only the
/// first element is kept when it is plotly.js, else everything the crate gives.
fn plotly_js() -> &'static str {
    static JS: OnceLock<String> = OnceLock::new();
    JS.get_or_init(|| {
        let all = Plot::offline_js_sources();
        const END: &str = "</script>";
        match all.find(END) {
            Some(i) if all[..i].contains(PLOTLY_BANNER) => all[..i + END.len()].to_owned(),
            _ => all,
        }
    })
}

/// The script that draws the figure once the page has loaded. It records the outcome on
/// `<body>` for scripts and tests: `data-cannula="drawn"` and the number of animation frames
/// plotly.js registered (`data-cannula-frames`), or `data-cannula-error`.
const DRAW: &str = r#"
function cannulaError(message) {
  document.body.setAttribute("data-cannula-error", String(message));
  console.error("cannula view: " + message);
}
window.addEventListener("error", function (e) { cannulaError(e.message); });
const figure = JSON.parse(document.getElementById("cannula-figure").textContent);
Plotly.newPlot("plot", figure).then(function (gd) {
  const frames = (gd._transitionData && gd._transitionData._frames) || [];
  document.body.setAttribute("data-cannula-frames", String(frames.length));
  document.body.setAttribute("data-cannula", "drawn");
}).catch(cannulaError);
"#;

/// The whole HTML document.
pub fn html(page: &Page) -> String {
    let mut out = String::with_capacity(5 << 20);
    out.push_str("<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    out.push_str(&format!("<title>{}</title>\n", escape_html(&page.title)));
    out.push_str(
        "<style>html, body { margin: 0; height: 100%; font-family: sans-serif; } \
         #plot { width: 100vw; height: 100vh; }</style>\n",
    );
    out.push_str(plotly_js());
    out.push_str("\n</head>\n<body>\n<div id=\"plot\"></div>\n");
    out.push_str(&format!(
        "<script type=\"application/json\" id=\"{DATA_ID}\">{}</script>\n",
        script_json(&page.data)
    ));
    out.push_str(&format!(
        "<script type=\"application/json\" id=\"cannula-figure\">{}</script>\n",
        script_text(&page.plot.to_json())
    ));
    out.push_str(&format!("<script>{DRAW}</script>\n</body>\n</html>\n"));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_plotly_is_embedded() {
        let js = plotly_js();
        assert!(js.starts_with("<script"), "{}", &js[..40]);
        assert!(js.contains(PLOTLY_BANNER));
        assert_eq!(js.matches("</script>").count(), 1);
        // MathJax (about 2 MB) is left out.
        assert!(js.len() + 1_000_000 < Plot::offline_js_sources().len());
    }

    #[test]
    fn json_cannot_close_its_element() {
        let v = serde_json::json!({"reason": "a </script><!-- b"});
        let text = script_json(&v);
        assert!(!text.contains('<'));
        assert_eq!(serde_json::from_str::<Value>(&text).unwrap(), v);
    }
}
