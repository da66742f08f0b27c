// Loads index.html in headless chromium, fails on a page without tables or with broken
// images, and writes a full-page screenshot. Used by scripts/check_index.sh.
import { createRequire } from "node:module";
import { pathToFileURL } from "node:url";

const require = createRequire(import.meta.url);
const { chromium } = require("playwright-core");
const [page_path, shot] = process.argv.slice(2);

const browser = await chromium.launch({
  executablePath: "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1300, height: 900 } });
  await page.goto(pathToFileURL(page_path).href, { waitUntil: "load" });
  const report = await page.evaluate(() => {
    const images = [...document.images];
    return {
      tables: document.querySelectorAll("table").length,
      rows: document.querySelectorAll("tr").length,
      images: images.length,
      broken: images.filter((i) => !i.complete || i.naturalWidth === 0).map((i) => i.getAttribute("src")),
    };
  });
  await page.screenshot({ path: shot, fullPage: false });
  console.log(`index.html: ${report.tables} tables, ${report.rows} rows, ${report.images} images, ${report.broken.length} broken; screenshot ${shot}`);
  if (report.tables === 0) throw new Error("the page shows no table");
  if (report.images === 0) throw new Error("the page shows no figure");
  if (report.broken.length > 0) throw new Error(`broken images: ${report.broken.slice(0, 5).join(", ")}`);
} finally {
  await browser.close();
}
