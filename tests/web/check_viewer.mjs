// The web viewer check: `dynasim run --rerun serve` serves rerun's web viewer, headless
// Chromium (Debian's, driven by playwright-core) loads it, and the page must receive the whole
// recording over gRPC and draw the scene. Run by .ci/run:
//
//   DYNASIM_BIN=target/debug/dynasim node tests/web/check_viewer.mjs OUT.png
//
// What it proves, beyond a connection:
// - the bytes the page received on the gRPC stream (counted by Chromium's network layer, as
//   they arrive) are at least those of the messages of the same run saved with
//   `--rerun save` (the .rrd's framing and closing index left out);
// - the 3-D view in the screenshot shows the scene: inside the World view's area of the
//   default layout (dynasim's blueprint, a 1280 × 720 page), the pool's grey, the reference
//   path's magenta and the trail's yellow each cover at least a stated number of pixels, where
//   the viewer loaded with nothing streamed shows (almost) none: that control is measured too
//   and must stay under the thresholds.
// Writes OUT.png (the viewer with the run) and OUT-empty.png (with nothing streamed).
// Exit status 0 when all holds, 1 otherwise (with the reason and the figures).
import { spawn, spawnSync } from 'node:child_process';
import { readFileSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const bin = process.env.DYNASIM_BIN ?? 'target/debug/dynasim';
const shot = process.argv[2] ?? 'web-viewer.png';
const emptyShot = shot.replace(/\.png$/, '') + '-empty.png';
const scenario = 'assets/scenarios/pool-obstacle.toml';
const webPort = 9190, grpcPort = 9976;
const deadline = Date.now() + 300_000;
// The World view of the default layout at 1280 × 720 (x, y, width, height; px), inside its
// borders: the viewer's left panels end at x = 200, the plots start at x = 668, the view's
// title bar ends at y = 52 and the time panel starts at y = 572.
const VIEW = { x: 210, y: 60, w: 440, h: 500 };
// Pixels of each kind the scene must show there (the run shows some 36 000, 860 and 1 000;
// the viewer with nothing streamed 5 000 greys of its text and frames, and no magenta or yellow).
const AT_LEAST = { pool: 20000, path: 200, trail: 200 };

let sim = null;
function fail(why) {
  console.error(`web viewer check FAILED: ${why}`);
  if (sim) sim.kill('SIGTERM');
  process.exit(1);
}

// The recording: the same run saved to a file. Its messages' bytes (the .rrd's framing and its
// closing index left out) are what the stream must carry at least: the gRPC stream wraps each
// of the same messages in a few bytes more.
function rrdMessageBytes(path) {
  const b = readFileSync(path);
  if (b.subarray(0, 4).toString() !== 'RRF2') fail(`${path}: not an .rrd (no RRF2 header)`);
  // A 12-byte stream header, then messages, each a 16-byte header (kind, length: u64 LE) and
  // its bytes, up to the end marker (kind 0).
  let at = 12, messages = 0, bytes = 0;
  while (at + 16 <= b.length) {
    const kind = Number(b.readBigUInt64LE(at)), len = Number(b.readBigUInt64LE(at + 8));
    at += 16;
    if (kind === 0) break;
    messages += 1; bytes += len; at += len;
  }
  return { messages, bytes, file: b.length };
}
const wallOf = (text) => (text.match(/simulated in ([0-9.]+) s wall/) ?? [])[1];
const dir = mkdtempSync(join(tmpdir(), 'dynasim-web-'));
const rrdPath = join(dir, 'run.rrd');
const saved = spawnSync(bin, ['run', scenario, '--rerun', 'save', rrdPath], { stdio: ['ignore', 'pipe', 'inherit'] });
if (saved.status !== 0) fail(`dynasim run --rerun save exited with ${saved.status}`);
const rrd = rrdMessageBytes(rrdPath);
rmSync(dir, { recursive: true, force: true });
const savedWall = wallOf(saved.stdout.toString());
console.log(`the run saved with --rerun save: ${rrd.messages} messages, ${rrd.bytes} bytes of them (${rrd.file} bytes of file), ${savedWall} s wall`);

sim = spawn(bin, [
  'run', scenario,
  '--rerun', 'serve', '--rerun-web-port', String(webPort), '--rerun-grpc-port', String(grpcPort),
  '--rerun-linger-s', '600',
], { stdio: ['ignore', 'pipe', 'inherit'] });
sim.on('exit', (code) => { if (code !== null && code !== 0) fail(`dynasim exited with ${code}`); });

let simOut = '';
const url = await new Promise((resolve) => {
  let buf = '';
  sim.stdout.on('data', (d) => {
    buf += d.toString();
    simOut += d.toString();
    process.stdout.write(d);
    const m = buf.match(/rerun\s+open (\S+)/);
    if (m) resolve(m[1]);
  });
  setTimeout(() => resolve(null), 60_000);
});
if (!url) fail('dynasim printed no viewer URL');
console.log(`loading ${url}`);

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
    '--disable-background-networking', '--disable-component-update', '--no-first-run',
    '--disable-sync'],
});
const viewport = { width: 1280, height: 720 };

// Counts the scene's pixels in VIEW of a PNG screenshot, decoded by the browser itself.
const counter = await browser.newPage();
async function scenePixels(png) {
  return counter.evaluate(async ({ b64, view }) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(view.x, view.y, view.w, view.h).data;
    const n = { pool: 0, path: 0, trail: 0 };
    for (let i = 0; i < d.length; i += 4) {
      const [r, gr, b] = [d[i], d[i + 1], d[i + 2]];
      if (r > 170 && gr < 110 && b > 100 && r - gr > 100) n.path += 1; // srgb(230, 40, 160)
      else if (r > 200 && gr > 130 && b < 110) n.trail += 1; // srgb(255, 200, 30)
      else if (Math.max(r, gr, b) - Math.min(r, gr, b) < 12 && r > 60 && r < 195) n.pool += 1; // the deck and walls
    }
    return n;
  }, { b64: png.toString('base64'), view: VIEW });
}
const enough = (n) => Object.keys(AT_LEAST).every((k) => n[k] >= AT_LEAST[k]);
const show = (n) => Object.keys(AT_LEAST).map((k) => `${k} ${n[k]} (at least ${AT_LEAST[k]})`).join(', ');

// The control: the viewer with nothing streamed (its own page, no recording URL).
{
  const page = await browser.newPage({ viewport });
  await page.goto(new URL(url).origin + '/', { waitUntil: 'load', timeout: 120_000 });
  const ready = () => page.locator('canvas').count();
  while (Date.now() < deadline && (await ready()) === 0) await page.waitForTimeout(1_000);
  await page.waitForTimeout(15_000);
  const png = await page.screenshot({ path: emptyShot });
  const n = await scenePixels(png);
  console.log(`the viewer with nothing streamed: ${show(n)}; screenshot ${emptyShot}`);
  if (Object.keys(AT_LEAST).some((k) => n[k] >= AT_LEAST[k])) {
    fail(`the empty viewer already shows as many scene pixels of a kind as the check asks for: ${show(n)}`);
  }
  await page.close();
}

const page = await browser.newPage({ viewport });
let readMessagesOk = false;
const consoleLines = [];
page.on('console', (m) => { consoleLines.push(m.text()); if (process.env.VERBOSE) console.log(`[console] ${m.text()}`); });
page.on('response', async (r) => {
  if (r.url().includes(`:${grpcPort}/`)) {
    if (r.url().endsWith('/ReadMessages') && r.status() === 200) readMessagesOk = true;
    console.log(`[grpc] ${r.status()} ${r.url()}`);
  }
});
// Bytes of the gRPC responses as they arrive (a stream that stays open never "finishes", so
// the response sizes of finished requests would say nothing).
const cdp = await page.context().newCDPSession(page);
await cdp.send('Network.enable');
const grpcRequests = new Set();
let grpcBytes = 0;
cdp.on('Network.requestWillBeSent', (e) => { if (e.request.url.includes(`:${grpcPort}/`)) grpcRequests.add(e.requestId); });
cdp.on('Network.dataReceived', (e) => { if (grpcRequests.has(e.requestId)) grpcBytes += e.dataLength; });

await page.goto(url, { waitUntil: 'load', timeout: 120_000 });

// The wasm app takes 30–60 s to start here; then it opens the gRPC stream and reads it.
// The viewer logs "Streaming messages from gRPC endpoint" once it reads the stream.
const streaming = () => consoleLines.some((l) => l.includes('Streaming messages from gRPC endpoint'));
while (Date.now() < deadline && !(readMessagesOk && streaming())) {
  await page.waitForTimeout(2_000);
}
if (!readMessagesOk || !streaming()) {
  await page.screenshot({ path: shot });
  fail(`the page did not read the stream (ReadMessages 200: ${readMessagesOk}, streaming logged: ${streaming()})`);
}
// Until the whole recording has arrived and the view draws it, or nothing more arrives for
// 30 s (or the deadline).
let n = { pool: 0, path: 0, trail: 0 };
let seen = -1, grew = Date.now();
while (Date.now() < deadline) {
  await page.waitForTimeout(3_000);
  n = await scenePixels(await page.screenshot());
  if (grpcBytes !== seen) { seen = grpcBytes; grew = Date.now(); }
  if (enough(n) && (grpcBytes >= rrd.bytes || Date.now() - grew > 30_000)) break;
}
// One more look once all is in, so the picture is the settled one.
await page.waitForTimeout(3_000);
n = await scenePixels(await page.screenshot({ path: shot }));
console.log(`gRPC bytes received ${grpcBytes} (the saved recording's messages: ${rrd.bytes}); the 3-D view: ${show(n)}; screenshot ${shot}`);
await browser.close();
sim.kill('SIGTERM');
if (grpcBytes < rrd.bytes) {
  // Both runs batch every 4096 frames; a run longer than half a second of wall time also
  // flushes on the clock, and then the two may be cut into chunks differently.
  fail(`the page received ${grpcBytes} bytes of the stream, fewer than the recording's messages (${rrd.bytes} bytes); the runs took ${savedWall} s (save) and ${wallOf(simOut)} s (serve) of wall time`);
}
if (!enough(n)) fail(`the 3-D view does not show the scene: ${show(n)}`);
console.log('web viewer check passed');
process.exit(0);
