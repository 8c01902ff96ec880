// Page-level test of the illume web page in headless Chromium (Debian's /usr/bin/chromium via
// playwright-core).
//
//   node web/e2e/check.mjs URL REF_DIR [SCREENSHOT.png]
//
// REF_DIR holds the native renders of the page's default scene (the teapot in the common scene,
// 640×480, 8-bit sRGB), made by the CLI:
//   illume render models/teapot/teapot.obj --size 640x480 --shading S -o REF_DIR/teapot-S.png
// for S in flat, gouraud, phong. The canvas must equal them within TOLERANCE (below).
// Prints one line per check, then "N passed, M failed"; exits 1 on any failure.
//
// With MEASURE=1 it also times WebRenderer.render() in the page (2 warm-up + 10 frames, median)
// for the scenes in MEASURE_SCENES and prints one JSON line per scene.
import { chromium } from 'playwright-core';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const [url = 'http://127.0.0.1:8799/', refDir = 'web/e2e/ref', shot = 'web/screenshot.png'] =
  process.argv.slice(2);

// Equal pixels: the canvas must be bit-identical to the native PNG. Native x86-64 and wasm32
// run the same Rust code on IEEE-754 f32 with no fused multiply-add (Rust never contracts),
// glam's SSE2 and scalar paths do the same operations in the same order, and the sRGB encoder is
// a table search; the only possible source of a difference is the libm behind sin/cos/powf
// (glibc natively, Rust's libm port on wasm32), which may differ in the last bit. Every scene
// checked here came out bit-identical, so the tolerance is zero; if a future scene is not, the
// line printed says how many pixels differ and by how much (expect ±1 code at most).
const TOLERANCE = { maxCodeDiff: 0, maxOutlierFraction: 0 };

let passed = 0;
let failed = 0;
function check(name, ok, detail = '') {
  if (ok) passed++; else failed++;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${name}${detail ? ` — ${detail}` : ''}`);
}

const profile = mkdtempSync(join(tmpdir(), 'illume-chromium-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
  headless: true,
  viewport: { width: 1280, height: 860 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--disable-dev-shm-usage'],
});
const page = context.pages()[0] ?? await context.newPage();
const consoleErrors = [];
page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
page.on('pageerror', (e) => consoleErrors.push(`pageerror: ${e.message}`));
page.on('requestfailed', (r) => consoleErrors.push(`request failed: ${r.url()}`));
page.on('response', (r) => { if (r.status() >= 400) consoleErrors.push(`HTTP ${r.status()} ${r.url()}`); });

const frames = () => page.evaluate(() => window.__illume.frames);
/** Runs `action`, then waits for the page to have drawn a new frame. */
async function andRender(action) {
  const before = await frames();
  await action();
  await page.waitForFunction((n) => window.__illume.frames > n, before, { timeout: 20000 });
}
const message = () => page.evaluate(() => window.__illume.message);

/** Compares the canvas (optionally only columns [x0, x1)) with a reference PNG. */
async function compare(refName, x0 = 0, x1 = Infinity) {
  const b64 = readFileSync(join(refDir, refName)).toString('base64');
  return page.evaluate(async ({ b64, x0, x1, maxCodeDiff }) => {
    const blob = await (await fetch(`data:image/png;base64,${b64}`)).blob();
    const bmp = await createImageBitmap(blob, { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
    const off = new OffscreenCanvas(bmp.width, bmp.height);
    const octx = off.getContext('2d');
    octx.drawImage(bmp, 0, 0);
    const ref = octx.getImageData(0, 0, bmp.width, bmp.height).data;
    const canvas = document.getElementById('canvas');
    if (canvas.width !== bmp.width || canvas.height !== bmp.height) {
      return { error: `size ${canvas.width}x${canvas.height} vs reference ${bmp.width}x${bmp.height}` };
    }
    const got = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
    let differing = 0; let outliers = 0; let maxDiff = 0; let n = 0;
    const xe = Math.min(x1, bmp.width);
    for (let y = 0; y < bmp.height; y++) {
      for (let x = x0; x < xe; x++) {
        const i = (y * bmp.width + x) * 4;
        let d = 0;
        for (let c = 0; c < 3; c++) d = Math.max(d, Math.abs(got[i + c] - ref[i + c]));
        n++;
        if (d > 0) differing++;
        if (d > maxCodeDiff) outliers++;
        maxDiff = Math.max(maxDiff, d);
      }
    }
    return { n, differing, outliers, maxDiff };
  }, { b64, x0, x1: Number.isFinite(x1) ? x1 : 1e9, maxCodeDiff: TOLERANCE.maxCodeDiff });
}
function matches(name, res) {
  const ok = !res.error && res.outliers <= TOLERANCE.maxOutlierFraction * res.n;
  check(name, ok, res.error ?? `${res.differing} of ${res.n} pixels differ, ${res.outliers} by more than ${TOLERANCE.maxCodeDiff}, max ${res.maxDiff} codes`);
}
/** Fraction of pixels that differ between two RGBA snapshots. */
const snapshot = () => page.evaluate(() => {
  const c = document.getElementById('canvas');
  return Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data);
});
const changed = (a, b) => {
  let n = 0;
  for (let i = 0; i < a.length; i += 4) if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) n++;
  return n / (a.length / 4);
};

try {
  await page.goto(url, { waitUntil: 'load' });
  await page.waitForFunction(() => window.__illume?.ready === true, null, { timeout: 30000 });
  check('page loads and renders', (await frames()) >= 1, `first frame ${(await page.evaluate(() => window.__illume.lastMs)).toFixed(1)} ms`);
  check('no console errors on load', consoleErrors.length === 0, consoleErrors.join(' | '));

  // 1. The default view is the native render of the teapot, per frequency.
  matches('canvas equals the native render (phong)', await compare('teapot-phong.png'));
  const phong = await snapshot();
  await andRender(() => page.selectOption('#shading', 'flat'));
  const flat = await snapshot();
  check('switching to flat shading changes the image', changed(phong, flat) > 0.01,
    `${(100 * changed(phong, flat)).toFixed(1)} % of pixels changed`);
  matches('canvas equals the native render (flat)', await compare('teapot-flat.png'));
  await andRender(() => page.selectOption('#shading', 'gouraud'));
  matches('canvas equals the native render (gouraud)', await compare('teapot-gouraud.png'));

  // 2. Split view: flat on the left, phong on the right, each equal to its native render.
  await andRender(() => page.selectOption('#shading', 'flat'));
  await andRender(() => page.check('#split'));
  await andRender(() => page.selectOption('#compare', 'phong'));
  const col = await page.evaluate(() => window.__illume.renderer.split_column());
  matches(`split view, left of column ${col} equals native flat`, await compare('teapot-flat.png', 0, col));
  matches(`split view, right of column ${col} equals native phong`, await compare('teapot-phong.png', col));
  check('split line and labels are shown', await page.isVisible('#split-line')
    && (await page.textContent('#split-left')) === 'flat' && (await page.textContent('#split-right')) === 'Phong');
  await andRender(() => page.uncheck('#split'));
  await andRender(() => page.selectOption('#shading', 'phong'));

  // 3. A bad OBJ shows an error and leaves the page working.
  await page.setInputFiles('#file', {
    name: 'bad.obj', mimeType: 'text/plain',
    buffer: Buffer.from('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n'),
  });
  await page.waitForFunction(() => window.__illume.message !== '', null, { timeout: 10000 });
  const msg = await message();
  check('a bad OBJ shows an error naming file and line', (await page.isVisible('#message')) && msg.includes('bad.obj:4'), msg);
  check('the model stays after the bad OBJ', (await page.evaluate(() => window.__illume.model)) === 'teapot');
  await andRender(() => page.selectOption('#shading', 'flat'));
  await andRender(() => page.selectOption('#shading', 'phong'));
  matches('the page still renders after the bad OBJ', await compare('teapot-phong.png'));
  await page.click('#message-close');

  // 3b. Issue 45: a dropped OBJ whose normal index wraps tobj's arithmetic (a panic before the
  // fix) shows its error and leaves the page working.
  await page.evaluate((text) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], 'wrap.obj', { type: 'text/plain' }));
    window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 1\nf 1//6148914691236517206 2//1 3//1\n');
  await page.waitForFunction(() => window.__illume.message !== '', null, { timeout: 10000 });
  const wrapMsg = await message();
  check('a dropped OBJ with a wrapping index shows its error', wrapMsg.includes('wrap.obj:6: face normal index out of bounds'), wrapMsg);
  check('the model stays after the wrapping OBJ', (await page.evaluate(() => window.__illume.model)) === 'teapot');
  await andRender(() => page.selectOption('#shading', 'flat'));
  await andRender(() => page.selectOption('#shading', 'phong'));
  matches('the page still renders after the wrapping OBJ', await compare('teapot-phong.png'));
  await page.click('#message-close');

  // 4. Drag and drop of a good OBJ (a tetrahedron).
  const tet = 'v 0 1 0\nv -1 -1 1\nv 1 -1 1\nv 0 -1 -1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n';
  await andRender(() => page.evaluate((text) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], 'tet.obj', { type: 'text/plain' }));
    window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, tet));
  const tetShot = await snapshot();
  check('a dropped OBJ loads', (await page.evaluate(() => window.__illume.model)) === 'user:tet.obj'
    && (await page.evaluate(() => window.__illume.renderer.triangle_count())) === 4
    && (await message()) === '' && changed(phong, tetShot) > 0.05);

  // 5. Model menu: a built-in model and the fetched bunny.
  await andRender(() => page.selectOption('#model', 'suzanne'));
  check('built-in model from the menu', (await page.evaluate(() => window.__illume.renderer.model_name())) === 'suzanne');
  matches('suzanne equals the native render', await compare('suzanne-phong.png'));
  await andRender(() => page.selectOption('#model', 'stanford-bunny'));
  check('the bunny is fetched and loaded', (await page.evaluate(() => window.__illume.renderer.triangle_count())) === 69451);
  matches('the bunny equals the native render', await compare('stanford-bunny-phong.png'));
  // 5b. Issue 38: the spot cow with its texture (MTL map_Kd), as the CLI renders it.
  await andRender(() => page.selectOption('#model', 'spot'));
  matches('the textured spot cow equals the native render', await compare('spot-phong.png'));
  // A dropped OBJ + MTL + PNG renders textured; without the PNG, untextured with a warning.
  const quad = 'mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n'
    + 'usemtl m\nf 1/1 2/2 3/3 4/4\n';
  const quadMtl = 'newmtl m\nKd 1 1 1\nKs 0 0 0\nmap_Kd spot_texture.png\n';
  const texture = [...readFileSync('models/spot/spot_texture.png')];
  const dropQuad = (withImage) => andRender(() => page.evaluate(([obj, mtl, png, withImage]) => {
    const dt = new DataTransfer();
    dt.items.add(new File([obj], 'quad.obj', { type: 'text/plain' }));
    dt.items.add(new File([mtl], 'quad.mtl', { type: 'text/plain' }));
    if (withImage) dt.items.add(new File([new Uint8Array(png)], 'spot_texture.png', { type: 'image/png' }));
    window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, [quad, quadMtl, texture, withImage]));
  await dropQuad(false);
  const bare = await snapshot();
  const bareMsg = await message();
  check('a textured OBJ dropped without its image warns and renders', bareMsg.includes('spot_texture.png'), bareMsg);
  await dropQuad(true);
  const textured = await snapshot();
  check('dropped with its image, the OBJ renders textured', (await message()) === '' && changed(bare, textured) > 0.2,
    `${(100 * changed(bare, textured)).toFixed(1)} % of pixels changed`);
  // 5c. Issue 40: a dropped .glb renders; a truncated one shows its error and the model stays.
  const glb = [...readFileSync('fuzz/seeds/gltf/quad-lights.glb')];
  const dropGlb = (bytes, name) => andRender(() => page.evaluate(([b, n]) => {
    const dt = new DataTransfer();
    dt.items.add(new File([new Uint8Array(b)], n, { type: 'model/gltf-binary' }));
    window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, [bytes, name]));
  await dropGlb(glb, 'quad.glb');
  const glbShot = await snapshot();
  check('a dropped .glb loads and renders', (await page.evaluate(() => window.__illume.model)) === 'user:quad.glb'
    && (await page.evaluate(() => window.__illume.renderer.triangle_count())) === 2
    && (await message()) === '' && changed(textured, glbShot) > 0.05);
  await page.evaluate(([b, n]) => {
    const dt = new DataTransfer();
    dt.items.add(new File([new Uint8Array(b)], n, { type: 'model/gltf-binary' }));
    window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, [glb.slice(0, 100), 'cut.glb']);
  await page.waitForFunction(() => window.__illume.message !== '', null, { timeout: 10000 });
  const cutMsg = await message();
  check('a truncated .glb shows its error', cutMsg.includes('cut.glb: not valid glTF'), cutMsg);
  check('the model stays after the truncated .glb', (await page.evaluate(() => window.__illume.model)) === 'user:quad.glb');
  await page.click('#message-close');
  await andRender(() => page.selectOption('#model', 'teapot'));
  matches('back to the teapot: native pixels again', await compare('teapot-phong.png'));

  // 6. Drag to rotate, wheel to zoom, double-click to reset.
  const box = await page.locator('#canvas').boundingBox();
  const cx = box.x + box.width / 2; const cy = box.y + box.height / 2;
  await andRender(async () => {
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    await page.mouse.move(cx + 80, cy + 30, { steps: 4 });
    await page.mouse.up();
  });
  const rotated = await snapshot();
  check('dragging rotates the view', changed(phong, rotated) > 0.05, `${(100 * changed(phong, rotated)).toFixed(1)} % changed`);
  await andRender(() => page.mouse.wheel(0, -400));
  check('the wheel zooms', changed(rotated, await snapshot()) > 0.05);
  await andRender(() => page.dblclick('#canvas'));
  matches('double-click resets to the native view', await compare('teapot-phong.png'));

  // 7. Lights and reflection models.
  await andRender(() => page.selectOption('#light-type', 'spot'));
  const spot = await snapshot();
  check('a Warn spot light changes the image', changed(phong, spot) > 0.05);
  await andRender(() => page.fill('#cone', '8'));
  check('narrowing the cone changes the image', changed(spot, await snapshot()) > 0.01);
  await andRender(() => page.check('#flaps'));
  await andRender(() => page.selectOption('#light-type', 'area'));
  await andRender(() => page.selectOption('#reflection', 'cook-torrance'));
  await andRender(() => page.selectOption('#metal', 'copper'));
  const copper = await snapshot();
  check('Cook–Torrance copper under an area light renders', changed(phong, copper) > 0.05 && (await message()) === '');
  await andRender(() => page.selectOption('#resolution', '960x540'));
  check('resolution change', (await page.evaluate(() => [document.getElementById('canvas').width, document.getElementById('canvas').height].join('x'))) === '960x540');

  // The screenshot: the teapot, flat | Phong split, under a Warn spot light.
  await andRender(() => page.selectOption('#resolution', '800x600'));
  await andRender(() => page.selectOption('#reflection', 'phong'));
  await andRender(() => page.selectOption('#light-type', 'spot'));
  await andRender(() => page.uncheck('#flaps'));
  await andRender(() => page.fill('#cone', '14'));
  await andRender(() => page.fill('#pos-x', '-1'));
  await andRender(() => page.fill('#ambient', '0.6'));
  await andRender(() => page.selectOption('#shading', 'flat'));
  await andRender(() => page.check('#split'));
  await andRender(() => page.selectOption('#compare', 'phong'));
  check('no error message before the screenshot', (await message()) === '', await message());
  await page.screenshot({ path: shot });
  check(`screenshot saved to ${shot}`, true);
  check('no console errors during the session', consoleErrors.length === 0, consoleErrors.join(' | '));

  if (process.env.MEASURE === '1') {
    const scenes = (process.env.MEASURE_SCENES ?? 'teapot:640x480:phong,stanford-bunny:1920x1080:phong').split(',');
    for (const s of scenes) {
      const [model, size, shading] = s.split(':');
      await andRender(() => page.selectOption('#model', model));
      await page.selectOption('#light-type', 'directional');
      await page.selectOption('#reflection', 'phong');
      await andRender(() => page.selectOption('#resolution', size));
      const res = await page.evaluate(({ shading }) => {
        const r = window.__illume.renderer;
        r.set_shading(shading);
        r.set_compare('');
        const total = []; const pipe = [];
        for (let i = 0; i < 12; i++) {
          const t = r.render();
          if (i >= 2) { total.push(t); pipe.push(r.frame_ms()); }
        }
        const med = (a) => a.sort((x, y) => x - y)[a.length >> 1];
        return { render_ms: med(total), frame_ms: med(pipe) };
      }, { shading });
      console.log(JSON.stringify({ browser: true, model, size, shading, ...res }));
    }
  }
} catch (e) {
  check('page test ran to the end', false, e.stack ?? String(e));
} finally {
  await context.close();
  rmSync(profile, { recursive: true, force: true });
}

console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
