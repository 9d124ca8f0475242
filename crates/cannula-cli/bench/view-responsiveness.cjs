// How responsive a `cannula view` page is in headless Chromium: the time from opening the
// page to plotly.js having drawn it, then the time of every slider step (one frame each,
// awaited and painted), then of a camera turn. A measurement, not a test (no timing is
// asserted anywhere); the figures are in docs/view.md.
//
//   npm install --prefix /tmp/pw playwright-core@1
//   cargo run --release -p cannula-cli -- view examples/paper-pair.toml -o /tmp/pair.html
//   NODE_PATH=/tmp/pw/node_modules node crates/cannula-cli/bench/view-responsiveness.cjs /tmp/pair.html
//
// Uses Debian's /usr/bin/chromium (CANNULA_CHROMIUM to change) with software WebGL
// (SwiftShader), as the tests do: a machine with a GPU draws faster.
"use strict";
const { chromium } = require("playwright-core");
const path = require("path");

function stats(ms) {
  if (ms.length === 0) return { n: 0 };
  const s = [...ms].sort((a, b) => a - b);
  const q = (p) => s[Math.min(s.length - 1, Math.floor(p * s.length))];
  const mean = s.reduce((a, b) => a + b, 0) / s.length;
  return { n: s.length, mean_ms: +mean.toFixed(1), median_ms: +q(0.5).toFixed(1),
           p95_ms: +q(0.95).toFixed(1), max_ms: +s[s.length - 1].toFixed(1) };
}

async function main() {
  const page_file = process.argv[2];
  if (!page_file) {
    console.error("usage: view-responsiveness.cjs PAGE.html");
    process.exit(2);
  }
  const browser = await chromium.launch({
    executablePath: process.env.CANNULA_CHROMIUM || "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
           "--use-angle=swiftshader", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  const context = await browser.newContext({ viewport: { width: 1400, height: 900 } });
  const page = await context.newPage();
  const errors = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  const t0 = Date.now();
  await page.goto("file://" + path.resolve(page_file), { timeout: 300000, waitUntil: "commit" });
  await page.waitForSelector("body[data-cannula=drawn]", { timeout: 300000 });
  const open_ms = Date.now() - t0;
  const result = await page.evaluate(async () => {
    const painted = () => new Promise((r) => requestAnimationFrame(() => setTimeout(r, 0)));
    const gd = document.getElementById("plot");
    const step = [];
    // The page's own player (`window.cannulaShow`, Plotly.react on the animated traces);
    // pages written before it have plotly.js animation frames instead.
    const frames = (gd._transitionData && gd._transitionData._frames) || [];
    const count = window.cannulaShow
      ? Number(document.body.getAttribute("data-cannula-frames"))
      : frames.length;
    for (let k = 0; k < count; k++) {
      const t = performance.now();
      if (window.cannulaShow) {
        await window.cannulaShow(k);
      } else {
        await Plotly.animate(gd, [frames[k].name], {
          mode: "immediate", frame: { duration: 0, redraw: true }, transition: { duration: 0 },
        });
      }
      await painted();
      step.push(performance.now() - t);
    }
    const turn = [];
    for (let i = 0; i < 20; i++) {
      const a = (2 * Math.PI * i) / 20;
      const t = performance.now();
      await Plotly.relayout(gd, { "scene.camera.eye": { x: 1.5 * Math.cos(a), y: 1.5 * Math.sin(a), z: 0.4 } });
      await painted();
      turn.push(performance.now() - t);
    }
    return { frames: count, step, turn, traces: gd.data.length };
  });
  await browser.close();
  const size = require("fs").statSync(page_file).size;
  console.log(JSON.stringify({
    page: page_file, bytes: size, frames: result.frames, traces: result.traces,
    open_to_drawn_ms: open_ms, slider_step: stats(result.step), camera_turn: stats(result.turn),
    console_errors: errors,
  }, null, 2));
  if (errors.length) process.exit(1);
}

main().catch((e) => { console.error(e); process.exit(1); });
