//! Interactive 3-D pages of `cannula view` (and `cannula reproduce`): one self-contained HTML
//! file per input, drawn by plotly.js.
//!
//! The figure (traces, layout) is built with the `plotly` crate (its typed layout, and traces
//! as plotly.js JSON where the typed ones lack an attribute) and written into the page as
//! JSON; plotly.js itself is embedded, as its official gl3d partial bundle (vendored in
//! `assets/`: scatter, scatter3d and mesh3d, the traces the pages draw; 1.7 MB against the
//! full bundle's 4.6 MB), so the page needs no network and no server. The numbers the
//! page states are also embedded, unrounded and in SI units, as
//! `<script type="application/json" id="cannula-data">`, for scripts and tests.
//!
//! - [`deployment`]: every shape of a deployment, animated, with the tip's path, the current
//!   shape coloured by its deviation from the earlier ones and the worst pair of eq. 14;
//! - [`configuration`]: one solved shape, each tube's part in its own colour (under `[loads]`
//!   the loaded shape, the unloaded one faint, the loads as arrows);
//! - [`design`]: the best design of a task with its obstacles, lumen and target;
//! - [`optimize`]: an optimised deployment with the baselines' E;
//! - [`loads`]: the arrows of the loads and the unloaded shapes, for both kinds of page;
//! - [`joints`]: each tube's extension and rotation against t, beside a deployment.
//!
//! A deployment is animated by the page's own player ([`Player`]): its frames are stored
//! compactly (per step only the changing coordinates, colours and names) and shown with
//! `Plotly.react` on a few traces, so a step redraws without plotly.js' animation frames.

pub mod configuration;
pub mod deployment;
pub mod design;
pub mod joints;
pub mod loads;
pub mod optimize;
mod scene;

use plotly::Plot;
use serde_json::Value;

/// The element id of the embedded data.
pub const DATA_ID: &str = "cannula-data";

/// plotly.js, the gl3d partial bundle of v3.3.1 (`assets/README.md`).
const PLOTLY_JS: &str = include_str!("../../assets/plotly-gl3d-3.3.1.min.js");

/// The banner at the start of [`PLOTLY_JS`].
#[cfg(test)]
const PLOTLY_BANNER: &str = "plotly.js (gl3d - minified) v3.3.1";

/// A page: its title, the figure and the data it states.
pub struct Page {
    /// The page's title (the browser tab).
    pub title: String,
    /// The figure.
    pub plot: Plot,
    /// Layout keys merged into the figure's layout (those the `plotly` crate's typed layout
    /// lacks, such as the 3-D scene's domain); `null` for none.
    pub layout: Value,
    /// The numbers the page shows, unrounded (SI units), embedded as JSON.
    pub data: Value,
    /// The animation, for a deployment.
    pub player: Option<Player>,
}

/// The animation of a deployment: for every step, what changes in each animated trace.
///
/// `frames[k][j]` updates trace `traces[j]` at step k (time `times[k]`): any of `x`, `y`,
/// `z` (mm), `c` (per-point colour values, also the second column of `customdata`), `L`
/// (the shape's length, mm: the first column of `customdata` is then the evenly spaced arc
/// length of each point), `name` and `meta` (read by the trace's hover template).
#[derive(Debug, Clone, Default)]
pub struct Player {
    /// t_k of each frame.
    pub times: Vec<f64>,
    /// The animated traces (indexes into the figure's data).
    pub traces: Vec<usize>,
    /// Per frame, per animated trace, its update.
    pub frames: Vec<Vec<Value>>,
}

impl Player {
    fn json(&self) -> Value {
        serde_json::json!({"t": self.times, "traces": self.traces, "frames": self.frames})
    }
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

/// How a tube is called on a page: `tube 2 (outer)`.
pub fn tube_name(robot: &cannula::Robot, index: usize) -> String {
    match &robot.tubes()[index].name {
        Some(name) => format!("tube {} ({name})", index + 1),
        None => format!("tube {}", index + 1),
    }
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

/// The `<script>` element holding plotly.js.
fn plotly_js() -> String {
    format!("<script>{PLOTLY_JS}</script>")
}

/// The script that draws the figure once the page has loaded, and plays a deployment.
///
/// It records the outcome on `<body>` for scripts and tests: `data-cannula="drawn"`, the
/// number of frames of the animation (`data-cannula-frames`) and the step shown
/// (`data-cannula-step`, 1-based), or `data-cannula-error`. A page opened with `#step=K`
/// shows step K first. `window.cannulaShow(k)` shows frame k (0-based) and returns a promise.
const DRAW: &str = r#"
function cannulaError(message) {
  document.body.setAttribute("data-cannula-error", String(message));
  console.error("cannula view: " + message);
}
window.addEventListener("error", function (e) { cannulaError(e.message); });
const figure = JSON.parse(document.getElementById("cannula-figure").textContent);
const playerNode = document.getElementById("cannula-frames");
const player = playerNode ? JSON.parse(playerNode.textContent) : null;
const gd = document.getElementById("plot");
function updated(trace, f) {
  const t = Object.assign({}, trace);
  if (f.x) t.x = f.x;
  if (f.y) t.y = f.y;
  if (f.z) t.z = f.z;
  if (f.name !== undefined) t.name = f.name;
  if (f.meta !== undefined) t.meta = f.meta;
  if (f.L !== undefined || f.c) {
    const n = (f.x || t.x).length;
    const s = new Array(n);
    for (let m = 0; m < n; m++) s[m] = f.L === undefined ? 0 : (n > 1 ? f.L * m / (n - 1) : 0);
    t.customdata = f.c ? s.map(function (v, m) { return [v, f.c[m]]; }) : s;
  }
  if (f.c) t.line = Object.assign({}, t.line, { color: f.c });
  return t;
}
let current = -1, busy = false, pending = null, playing = false;
const slider = document.getElementById("cannula-slider");
const label = document.getElementById("cannula-t");
const play = document.getElementById("cannula-play");
function apply(data, k) {
  player.traces.forEach(function (idx, j) { data[idx] = updated(data[idx], player.frames[k][j]); });
}
function mark(k) {
  current = k;
  slider.value = String(k);
  label.textContent = "t = " + player.t[k].toFixed(4) + "  (step " + (k + 1) + " of " + player.t.length + ")";
  document.body.setAttribute("data-cannula-step", String(k + 1));
}
function show(k) {
  const data = gd.data.slice();
  apply(data, k);
  mark(k);
  return Plotly.react(gd, data, Object.assign({}, gd.layout, { datarevision: k }));
}
window.cannulaShow = show;
function request(k) {
  if (busy) { pending = k; return; }
  busy = true;
  show(k).then(done, cannulaError);
}
function done() {
  busy = false;
  if (pending !== null) { const k = pending; pending = null; request(k); return; }
  if (playing) {
    if (current + 1 < player.t.length) requestAnimationFrame(function () { request(current + 1); });
    else stop();
  }
}
function stop() { playing = false; play.textContent = "\u25b6 play"; }
function start() {
  const hash = /step=(\d+)/.exec(location.hash);
  let k = player ? player.t.length - 1 : 0;
  if (player && hash) k = Math.min(Math.max(parseInt(hash[1], 10) - 1, 0), player.t.length - 1);
  if (player) {
    apply(figure.data, k);
    slider.max = String(player.t.length - 1);
    slider.addEventListener("input", function () { stop(); request(parseInt(slider.value, 10)); });
    play.addEventListener("click", function () {
      if (playing) { stop(); return; }
      playing = true;
      play.textContent = "\u275a\u275a pause";
      request(current + 1 < player.t.length ? current + 1 : 0);
    });
    mark(k);
  }
  return Plotly.newPlot(gd, figure.data, figure.layout, figure.config);
}
start().then(function () {
  document.body.setAttribute("data-cannula-frames", String(player ? player.t.length : 0));
  document.body.setAttribute("data-cannula", "drawn");
}).catch(cannulaError);
"#;

/// The figure as plotly.js reads it: the crate's JSON with [`Page::layout`] merged in.
pub fn figure_json(page: &Page) -> Value {
    let mut figure: Value =
        serde_json::from_str(&page.plot.to_json()).expect("the plotly crate writes JSON");
    if !page.layout.is_null() {
        scene::merge(&mut figure["layout"], page.layout.clone());
    }
    figure
}

/// The controls of the animation: play/pause, the time slider and the time shown.
const CONTROLS: &str = "<div id=\"cannula-controls\"><button id=\"cannula-play\" \
     type=\"button\">\u{25b6} play</button><input id=\"cannula-slider\" type=\"range\" min=\"0\" \
     max=\"0\" step=\"1\" value=\"0\" aria-label=\"time step\"><span id=\"cannula-t\"></span></div>\n";

/// The whole HTML document.
pub fn html(page: &Page) -> String {
    let mut out = String::with_capacity(5 << 20);
    out.push_str("<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    out.push_str(&format!("<title>{}</title>\n", escape_html(&page.title)));
    let plot_height = if page.player.is_some() {
        "calc(100vh - 44px)"
    } else {
        "100vh"
    };
    out.push_str(&format!(
        "<style>html, body {{ margin: 0; height: 100%; font-family: sans-serif; }} \
         #plot {{ width: 100vw; height: {plot_height}; }} \
         #cannula-controls {{ display: flex; align-items: center; gap: 12px; height: 44px; \
         padding: 0 12px; box-sizing: border-box; }} \
         #cannula-slider {{ flex: 1; }} #cannula-t {{ min-width: 16em; font-variant-numeric: \
         tabular-nums; }}</style>\n"
    ));
    out.push_str(&plotly_js());
    out.push_str("\n</head>\n<body>\n<div id=\"plot\"></div>\n");
    if page.player.is_some() {
        out.push_str(CONTROLS);
    }
    out.push_str(&format!(
        "<script type=\"application/json\" id=\"{DATA_ID}\">{}</script>\n",
        script_json(&page.data)
    ));
    out.push_str(&format!(
        "<script type=\"application/json\" id=\"cannula-figure\">{}</script>\n",
        script_json(&figure_json(page))
    ));
    if let Some(player) = &page.player {
        out.push_str(&format!(
            "<script type=\"application/json\" id=\"cannula-frames\">{}</script>\n",
            script_json(&player.json())
        ));
    }
    out.push_str(&format!("<script>{DRAW}</script>\n</body>\n</html>\n"));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plotly_is_embedded_whole_and_cannot_close_its_element() {
        let js = plotly_js();
        assert!(js.starts_with("<script>"), "{}", &js[..40]);
        assert!(js[..200].contains(PLOTLY_BANNER), "{}", &js[..200]);
        // The bundle's own text has no `</script`: only the element's end closes it.
        assert_eq!(js.to_lowercase().matches("</script").count(), 1);
        assert!(js.ends_with("</script>"));
    }

    #[test]
    fn json_cannot_close_its_element() {
        let v = serde_json::json!({"reason": "a </script><!-- b"});
        let text = script_json(&v);
        assert!(!text.contains('<'));
        assert_eq!(serde_json::from_str::<Value>(&text).unwrap(), v);
    }
}
