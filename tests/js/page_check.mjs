// Opens roachlab's live page (served by `roachlab foxglove`) in Debian's headless Chromium,
// driven by puppeteer-core, while the simulator stack drives a path, and checks what it draws.
//
// usage: node page_check.mjs http://HOST:PORT/ [--seconds S] [--screenshot FILE]
//   Waits for the page to connect and draw the robot, then watches window.roachlabView for S
//   seconds (default 6): the robot marker must move (more than 5 cm), stay near the desired path
//   (within 0.5 m of its polyline) and the page must draw the path, the trail, the MPC's
//   prediction, the command plot and the service table; the console must show no error and the
//   page no exception. Writes a screenshot if asked. Prints a JSON summary; exits 1 on failure.
import puppeteer from "puppeteer-core";

const args = process.argv.slice(2);
const url = args[0];
const opt = (name, dflt) => (args.includes(name) ? args[args.indexOf(name) + 1] : dflt);
const seconds = Number(opt("--seconds", 6));
const screenshot = opt("--screenshot", null);
const fail = async (browser, msg) => {
  console.error(`page_check: ${msg}`);
  if (browser) await browser.close();
  process.exit(1);
};

const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage"],
});
const page = await browser.newPage();
await page.setViewport({ width: 1280, height: 800 });
const problems = [];
page.on("console", (m) => { if (m.type() === "error") problems.push(`console: ${m.text()}`); });
page.on("pageerror", (e) => problems.push(`exception: ${e.message}`));
page.on("requestfailed", (r) => problems.push(`request failed: ${r.url()}`));
await page.goto(url, { waitUntil: "load" });
try {
  await page.waitForFunction(() => window.roachlabView?.robot && window.roachlabView.path.length > 1,
                             { timeout: 15000 });
} catch {
  await fail(browser, `no robot and path drawn within 15 s: ${JSON.stringify(await page.evaluate(() => window.roachlabView))}`);
}
const samples = [];
for (let t = 0; t < seconds * 4; ++t) {
  samples.push(await page.evaluate(() => ({ ...window.roachlabView.robot })));
  await new Promise((r) => setTimeout(r, 250));
}
const v = await page.evaluate(() => {
  const w = window.roachlabView;
  return { path: w.path, trail: w.trail.length, predicted: w.predicted.length,
           commands: w.commands.length, status: w.status, messages: w.messages, errors: w.errors,
           rows: document.querySelectorAll("#services tbody tr").length,
           poseText: document.getElementById("pose").textContent,
           connection: document.getElementById("connection").textContent };
});
if (screenshot) await page.screenshot({ path: screenshot });
await browser.close();

const segDist = (p, a, b) => {
  const dx = b.x - a.x, dy = b.y - a.y, L = dx * dx + dy * dy;
  const t = L > 0 ? Math.max(0, Math.min(1, ((p.x - a.x) * dx + (p.y - a.y) * dy) / L)) : 0;
  return Math.hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
};
const toPath = (p) => Math.min(...v.path.slice(1).map((b, i) => segDist(p, v.path[i], b)));
const moved = Math.hypot(samples.at(-1).x - samples[0].x, samples.at(-1).y - samples[0].y);
const worst = Math.max(...samples.map(toPath));
const summary = { moved_m: moved, farthest_from_path_m: worst, samples: samples.length, ...v, path: v.path.length };
const checks = [
  [moved > 0.05, `the robot marker moved ${moved.toFixed(3)} m`],
  [worst < 0.5, `the robot stayed within ${worst.toFixed(3)} m of the desired path`],
  [v.trail > 5 && v.predicted > 1 && v.commands > 10, "trail, prediction and command plot drawn"],
  [v.rows >= 3, `${v.rows} services in the table`],
  [problems.length === 0 && v.errors.length === 0, `no console error or exception (${[...problems, ...v.errors].join("; ")})`],
];
for (const [ok, what] of checks) if (!ok) await fail(null, `${what}: ${JSON.stringify(summary)}`);
console.log(JSON.stringify(summary));
