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

/// A page: its title, the 3-D figure, the panels beside it and the data it states.
pub struct Page {
    /// The page's title (the browser tab).
    pub title: String,
    /// The heading above the figure: plotly label text (escaped text with `<br>`, `<i>` and
    /// `<span style>`), which is also HTML; the page wraps it to the window's width.
    pub heading: String,
    /// The 3-D figure (its legend and colour bar beside the scene, no title).
    pub plot: Plot,
    /// Layout keys merged into the figure's layout (those the `plotly` crate's typed layout
    /// lacks); `null` for none.
    pub layout: Value,
    /// The 2-D panels beside the scene (below it in a narrow window), for a deployment.
    pub panels: Option<Panels>,
    /// The numbers the page shows, unrounded (SI units), embedded as JSON.
    pub data: Value,
    /// The animation, for a deployment.
    pub player: Option<Player>,
}

/// The 2-D panels of a page: each its own plotly figure in its own element, with one legend
/// above them all (HTML, so that it wraps instead of being cut).
pub struct Panels {
    /// The legend: HTML.
    pub legend: String,
    /// The panels: the element's id and the figure (`data`, `layout`) as plotly.js JSON.
    pub figures: Vec<(String, Value)>,
}

/// The animation of a deployment: for every step, what changes in each animated trace.
///
/// `frames[k][j]` updates trace `traces[j]` of the 3-D figure at step k (time `times[k]`):
/// any of `x`, `y`, `z` (mm), `c` (per-point colour values, also the second column of
/// `customdata`), `L` (the shape's length, mm: the first column of `customdata` is then the
/// evenly spaced arc length of each point), `name` and `meta` (read by the trace's hover
/// template). `panel_frames[k][j]` updates trace `panel_traces[j].1` of panel
/// `panel_traces[j].0` the same way.
#[derive(Debug, Clone, Default)]
pub struct Player {
    /// t_k of each frame.
    pub times: Vec<f64>,
    /// The animated traces of the 3-D figure (indexes into its data).
    pub traces: Vec<usize>,
    /// Per frame, per animated trace of the 3-D figure, its update.
    pub frames: Vec<Vec<Value>>,
    /// The animated traces of the panels: (panel, trace index in that panel's data).
    pub panel_traces: Vec<(usize, usize)>,
    /// Per frame, per animated trace of the panels, its update.
    pub panel_frames: Vec<Vec<Value>>,
}

impl Player {
    fn json(&self) -> Value {
        serde_json::json!({
            "t": self.times,
            "traces": self.traces,
            "frames": self.frames,
            "panel_traces": self.panel_traces,
            "panel_frames": self.panel_frames,
        })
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

/// The script that draws the figures once the page has loaded, and plays a deployment.
///
/// It records the outcome on `<body>` for scripts and tests: `data-cannula="drawn"`, the
/// number of frames of the animation (`data-cannula-frames`) and the step shown
/// (`data-cannula-step`, 1-based), or `data-cannula-error`. A page opened with `#step=K`
/// shows step K first. `window.cannulaShow(k)` shows frame k (0-based) and returns a promise.
/// Every figure is drawn with plotly.js' `responsive` option and no fixed size: it fills its
/// element, which the page's style sizes to the window.
const DRAW: &str = r#"
function cannulaError(message) {
  document.body.setAttribute("data-cannula-error", String(message));
  console.error("cannula view: " + message);
}
window.addEventListener("error", function (e) { cannulaError(e.message); });
const figure = JSON.parse(document.getElementById("cannula-figure").textContent);
const panelsNode = document.getElementById("cannula-panel-figures");
const panels = panelsNode ? JSON.parse(panelsNode.textContent) : [];
const playerNode = document.getElementById("cannula-frames");
const player = playerNode ? JSON.parse(playerNode.textContent) : null;
const gd = document.getElementById("plot");
const panelDivs = panels.map(function (p) { return document.getElementById(p.id); });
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
function apply(data, panelData, k) {
  player.traces.forEach(function (idx, j) { data[idx] = updated(data[idx], player.frames[k][j]); });
  player.panel_traces.forEach(function (pt, j) {
    panelData[pt[0]][pt[1]] = updated(panelData[pt[0]][pt[1]], player.panel_frames[k][j]);
  });
}
function mark(k) {
  current = k;
  slider.value = String(k);
  label.textContent = "t = " + player.t[k].toFixed(4) + "  (step " + (k + 1) + " of " + player.t.length + ")";
  document.body.setAttribute("data-cannula-step", String(k + 1));
}
function show(k) {
  const data = gd.data.slice();
  const panelData = panelDivs.map(function (d) { return d.data.slice(); });
  apply(data, panelData, k);
  mark(k);
  const drawn = [Plotly.react(gd, data, Object.assign({}, gd.layout, { datarevision: k }))];
  panelDivs.forEach(function (d, i) {
    drawn.push(Plotly.react(d, panelData[i], Object.assign({}, d.layout, { datarevision: k })));
  });
  return Promise.all(drawn);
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
    apply(figure.data, panels.map(function (p) { return p.data; }), k);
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
  const drawn = [Plotly.newPlot(gd, figure.data, figure.layout, figure.config)];
  panels.forEach(function (p, i) {
    drawn.push(Plotly.newPlot(panelDivs[i], p.data, p.layout, p.config || figure.config));
  });
  return Promise.all(drawn);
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

/// The page's style (`{WIDE}` stands for [`WIDE`]). The body is a column filling the window: the heading (wrapped to the
/// width), the figures, the player. The figures are a grid: the 3-D scene alone, or with the
/// panels — beside it, in a column of their own, from [`WIDE`] px wide; below it, side by
/// side, in narrower windows. Rows and columns have minimum sizes, so that a small window
/// scrolls rather than squeezing a figure.
const STYLE: &str = "html, body { margin: 0; font-family: sans-serif; color: #222; } \
body { display: flex; flex-direction: column; height: 100vh; } \
#cannula-title { flex: none; margin: 0; padding: 10px 16px 6px; font-size: 16px; \
font-weight: normal; line-height: 1.4; overflow-wrap: anywhere; } \
#cannula-main { flex: 1 1 auto; min-height: 420px; display: grid; \
grid-template-columns: minmax(0, 1fr); grid-template-rows: minmax(420px, 1fr); } \
#cannula-main.with-panels { min-height: 560px; \
grid-template-rows: minmax(320px, 3fr) minmax(240px, 2fr); } \
#plot { min-width: 0; min-height: 0; } \
#cannula-panels { min-width: 0; min-height: 0; display: grid; gap: 0 16px; padding: 0 12px; \
grid-template-columns: minmax(0, 1fr) minmax(0, 1fr); grid-template-rows: auto minmax(0, 1fr); } \
#cannula-tubes { grid-column: 1 / -1; font-size: 13px; line-height: 1.6; padding: 4px 0; \
overflow-wrap: anywhere; } \
#cannula-tubes .tube { white-space: nowrap; margin-right: 14px; } \
#cannula-tubes svg { vertical-align: middle; margin-right: 4px; } \
.cannula-panel { min-width: 0; min-height: 0; } \
@media (min-width: {WIDE}px) { \
#cannula-main.with-panels { min-height: 480px; \
grid-template-columns: minmax(0, 1fr) clamp(340px, 27vw, 560px); \
grid-template-rows: minmax(480px, 1fr); } \
#cannula-panels { grid-template-columns: minmax(0, 1fr); \
grid-template-rows: auto minmax(0, 1fr) minmax(0, 1fr); padding: 8px 12px 0 0; } } \
#cannula-controls { flex: none; display: flex; align-items: center; gap: 12px; height: 44px; \
padding: 0 12px; box-sizing: border-box; } \
#cannula-slider { flex: 1; min-width: 0; } \
#cannula-t { min-width: 16em; font-variant-numeric: tabular-nums; }";

/// The window width (px) from which the panels are beside the scene rather than below it.
pub const WIDE: u32 = 1200;

/// The page's figures: the 3-D scene's element, and the panels' legend and elements.
fn figures_html(page: &Page) -> String {
    let Some(panels) = &page.panels else {
        return "<main id=\"cannula-main\"><div id=\"plot\"></div></main>\n".to_owned();
    };
    let mut out = String::from(
        "<main id=\"cannula-main\" class=\"with-panels\"><div id=\"plot\"></div>\
         <aside id=\"cannula-panels\">",
    );
    out.push_str(&format!(
        "<div id=\"cannula-tubes\">{}</div>",
        panels.legend
    ));
    for (id, _) in &panels.figures {
        out.push_str(&format!(
            "<div id=\"{}\" class=\"cannula-panel\"></div>",
            escape_html(id)
        ));
    }
    out.push_str("</aside></main>\n");
    out
}

/// The whole HTML document.
pub fn html(page: &Page) -> String {
    let mut out = String::with_capacity(5 << 20);
    out.push_str("<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    out.push_str(&format!("<title>{}</title>\n", escape_html(&page.title)));
    out.push_str(&format!(
        "<style>{}</style>\n",
        STYLE.replace("{WIDE}", &WIDE.to_string())
    ));
    out.push_str(&plotly_js());
    out.push_str("\n</head>\n<body>\n");
    out.push_str(&format!("<h1 id=\"cannula-title\">{}</h1>\n", page.heading));
    out.push_str(&figures_html(page));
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
    if let Some(panels) = &page.panels {
        let figures: Vec<Value> = panels
            .figures
            .iter()
            .map(|(id, f)| {
                let mut f = f.clone();
                f["id"] = Value::String(id.clone());
                f
            })
            .collect();
        out.push_str(&format!(
            "<script type=\"application/json\" id=\"cannula-panel-figures\">{}</script>\n",
            script_json(&Value::Array(figures))
        ));
    }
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
