// The web viewer check: `dynasim run --rerun serve` serves rerun's web viewer, headless
// Chromium (Debian's, driven by playwright-core) loads it, and the page must receive the
// recording over gRPC and draw it. Writes a screenshot. Run by .ci/run:
//
//   DYNASIM_BIN=target/debug/dynasim node tests/web/check_viewer.mjs OUT.png
//
// Exit status 0 when the page loaded and read the stream, 1 otherwise (with the reason).
import { spawn } from 'node:child_process';
import { chromium } from 'playwright-core';

const bin = process.env.DYNASIM_BIN ?? 'target/debug/dynasim';
const shot = process.argv[2] ?? 'web-viewer.png';
const webPort = 9190, grpcPort = 9976;
const deadline = Date.now() + 240_000;

function fail(why) {
  console.error(`web viewer check FAILED: ${why}`);
  process.exit(1);
}

const sim = spawn(bin, [
  'run', 'assets/scenarios/pool-obstacle.toml',
  '--rerun', 'serve', '--rerun-web-port', String(webPort), '--rerun-grpc-port', String(grpcPort),
  '--rerun-linger-s', '600',
], { stdio: ['ignore', 'pipe', 'inherit'] });
sim.on('exit', (code) => { if (code !== null && code !== 0) fail(`dynasim exited with ${code}`); });

const url = await new Promise((resolve) => {
  let buf = '';
  sim.stdout.on('data', (d) => {
    buf += d.toString();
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
const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
let grpcResponses = 0, grpcBytes = 0, readMessagesOk = false;
const consoleLines = [];
page.on('console', (m) => { consoleLines.push(m.text()); console.log(`[console] ${m.text()}`); });
page.on('response', async (r) => {
  if (r.url().includes(`:${grpcPort}/`)) {
    grpcResponses += 1;
    if (r.url().endsWith('/ReadMessages') && r.status() === 200) readMessagesOk = true;
    console.log(`[grpc] ${r.status()} ${r.url()}`);
  }
});
page.on('requestfinished', async (req) => {
  if (req.url().includes(`:${grpcPort}/`)) {
    const s = await req.sizes().catch(() => null);
    if (s) grpcBytes += s.responseBodySize;
  }
});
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
// Let the viewer draw what it received.
await page.waitForTimeout(25_000);
const canvas = await page.locator('canvas').count();
await page.screenshot({ path: shot });
console.log(`gRPC responses ${grpcResponses}, body bytes ${grpcBytes}, canvases ${canvas}; screenshot ${shot}`);
await browser.close();
sim.kill('SIGTERM');
if (canvas === 0) fail('no canvas on the page');
console.log('web viewer check passed');
process.exit(0);
