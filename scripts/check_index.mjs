// Loads a sweep's report in headless chromium (WebGL by SwiftShader) and fails unless:
// - index.html shows tables and figures, no image is broken, and every relative link and
//   image of the page resolves to a file;
// - one replay page (the first the report links) loads without console errors, draws a canvas
//   that is not blank, draws another arm when the time slider moves, and another picture when
//   the method selector picks one method.
// Writes screenshots of both pages beside index.html. Used by scripts/check_index.sh.
import { createRequire } from "node:module";
import { existsSync } from "node:fs";
import { fileURLToPath, pathToFileURL } from "node:url";

const require = createRequire(import.meta.url);
const { chromium } = require("playwright-core");
const [indexPath, shot, replayShot] = process.argv.slice(2);

const browser = await chromium.launch({
  executablePath: "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"],
});
const failures = [];
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  const indexErrors = [];
  page.on("pageerror", (e) => indexErrors.push(e.message));
  page.on("console", (m) => { if (m.type() === "error") indexErrors.push(m.text()); });
  await page.goto(pathToFileURL(indexPath).href, { waitUntil: "load" });
  const report = await page.evaluate(() => {
    const images = [...document.images];
    const links = [...document.querySelectorAll("a[href]")].map((a) => a.href);
    return {
      tables: document.querySelectorAll("table").length,
      rows: document.querySelectorAll("tr").length,
      images: images.length,
      sources: images.map((i) => i.src),
      broken: images.filter((i) => i.complete && i.naturalWidth === 0).map((i) => i.getAttribute("src")),
      links,
      replays: [...document.querySelectorAll("a[href]")].filter((a) => a.textContent === "3D replay").map((a) => a.href),
    };
  });
  await page.screenshot({ path: shot, fullPage: false });
  const unresolved = [...report.links, ...report.sources]
    .filter((u) => u.startsWith("file:"))
    .map((u) => fileURLToPath(u.split("#")[0]))
    .filter((p) => !existsSync(p));
  console.log(`index.html: ${report.tables} tables, ${report.rows} rows, ${report.images} images, ${report.broken.length} broken, ${report.links.length} links, ${unresolved.length} unresolved, ${report.replays.length} replays; screenshot ${shot}`);
  if (report.tables === 0) failures.push("the page shows no table");
  if (report.images === 0) failures.push("the page shows no figure");
  if (report.broken.length > 0) failures.push(`broken images: ${report.broken.slice(0, 5).join(", ")}`);
  if (unresolved.length > 0) failures.push(`unresolved links: ${unresolved.slice(0, 5).join(", ")}`);
  if (indexErrors.length > 0) failures.push(`index.html console errors: ${indexErrors.join("; ")}`);
  if (report.replays.length === 0) failures.push("the report links no replay page");

  if (report.replays.length > 0) {
    const replay = await browser.newPage({ viewport: { width: 1200, height: 800 } });
    const errors = [];
    replay.on("pageerror", (e) => errors.push(e.message));
    replay.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
    await replay.goto(report.replays[0], { waitUntil: "load" });
    await replay.waitForFunction(() => window.replayReady === true, null, { timeout: 20000 });
    // A fingerprint of the drawn canvas: distinct colours and a hash of the pixels.
    const picture = () => replay.evaluate(() => {
      const view = document.getElementById("view");
      const c = document.createElement("canvas");
      c.width = view.width;
      c.height = view.height;
      const g = c.getContext("2d");
      g.drawImage(view, 0, 0);
      const px = g.getImageData(0, 0, c.width, c.height).data;
      const colours = new Set();
      let hash = 0;
      for (let i = 0; i < px.length; i += 4) {
        const v = (px[i] << 16) | (px[i + 1] << 8) | px[i + 2];
        if (colours.size < 5000) colours.add(v);
        hash = (hash * 31 + v) >>> 0;
      }
      return { colours: colours.size, hash };
    });
    const first = await picture();
    await replay.evaluate(() => {
      const s = document.getElementById("time");
      s.value = String(Math.floor(Number(s.max) / 3));
      s.dispatchEvent(new Event("input"));
    });
    const moved = await picture();
    await replay.selectOption("#method", "0");
    const one = await picture();
    await replay.screenshot({ path: replayShot });
    console.log(`replay ${report.replays[0]}: ${first.colours} colours; slider ${moved.hash !== first.hash ? "changes" : "does not change"} the picture; method selector ${one.hash !== moved.hash ? "changes" : "does not change"} it; ${errors.length} console errors; screenshot ${replayShot}`);
    if (first.colours < 20) failures.push(`the replay canvas looks blank (${first.colours} colours)`);
    if (moved.hash === first.hash) failures.push("moving the time slider does not change the drawn arm");
    if (one.hash === moved.hash) failures.push("the method selector does not change the picture");
    if (errors.length > 0) failures.push(`replay console errors: ${errors.join("; ")}`);
  }
} finally {
  await browser.close();
}
if (failures.length > 0) {
  console.error(`FAILED:\n  ${failures.join("\n  ")}`);
  process.exit(1);
}
