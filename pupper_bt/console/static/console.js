// The Pupper console page: no framework, no build step, nothing fetched from outside.
"use strict";
(function () {
  const $ = (id) => document.getElementById(id);
  // The response that served this page set the token's cookie, which every request and the
  // WebSocket carry from now on: the token leaves the address bar (and so the history, bookmarks
  // and screenshots), and is never put in another URL.
  if (new URLSearchParams(location.search).has("token")) {
    history.replaceState(null, "", location.pathname + location.hash);
  }
  const state = { client: null, control: false, plan: null, ws: null, recorder: null,
                  trail: [], trailLength: 0, lastRunStatus: null, lastRunId: null };
  const stats = { frames: 0, fps: 0, stopSentAt: null, runPressedAt: null, firstMotionAt: null,
                  lastPose: null, scaleBar: null, treeZoom: 1, lastBeatAt: null, maxBeatGapMs: 0 };
  window.consoleStats = stats;  // read by the tests and bench/bench_console.py

  function headers(extra) {
    const h = Object.assign({}, extra || {});
    if (state.client) h["X-Console-Client"] = state.client;
    return h;
  }
  function say(text, isError) {
    const m = $("message");
    m.textContent = text || "";
    m.className = isError ? "error" : "";
  }
  async function api(path, body, contentType) {
    const init = { method: body === undefined ? "GET" : "POST",
                   headers: headers(body === undefined ? {} : { "Content-Type": contentType || "application/json" }) };
    if (body !== undefined) init.body = contentType ? body : JSON.stringify(body);
    let response;
    try { response = await fetch(path, init); }
    catch (e) { throw new Error("the console server cannot be reached: is it still running?"); }
    let data = {};
    try { data = await response.json(); } catch (e) { /* an empty or non-JSON error page */ }
    if (!response.ok) throw new Error(data.error || `the server answered ${response.status}`);
    return data;
  }

  // ---- the WebSocket: live frames in, heartbeat and STOP out ---------------------------------
  function connect() {
    const url = `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`;
    const ws = new WebSocket(url);
    state.ws = ws;
    let beat = null;
    ws.onopen = () => {
      $("connection").textContent = "connected"; $("connection").className = "badge ok";
      beat = setInterval(() => {
        if (ws.readyState !== 1) return;
        ws.send('{"type":"beat"}');
        const now = performance.now();  // the longest the page itself went without beating
        if (stats.lastBeatAt !== null) stats.maxBeatGapMs = Math.max(stats.maxBeatGapMs, now - stats.lastBeatAt);
        stats.lastBeatAt = now;
      }, 100);
    };
    ws.onmessage = (event) => {
      const msg = JSON.parse(event.data);
      if (msg.type === "hello") {
        state.client = msg.client;
        const i = msg.info || {};
        $("info").textContent = `${i.backend || ""} backend · ${i.parser || ""} parser` +
                                (i.voice ? "" : " · no voice");
        $("talk").dataset.novoice = i.voice ? "" : "1";
      } else if (msg.type === "frame") {
        onFrame(msg);
      }
    };
    ws.onclose = (event) => {
      clearInterval(beat);
      state.ws = null; state.control = false;
      $("connection").textContent = "disconnected"; $("connection").className = "badge bad";
      if (event.code === 1013) say(event.reason || "too many pages are open on this console: close some", true);
      else if (event.code === 4403 || event.code === 1006 && !state.client) {
        say("this console needs its token: open the URL it printed at start (ending in ?token=...)", true);
      }
      setTimeout(connect, 1000);
    };
  }

  function setRole(control, anyController) {
    state.control = control;
    $("role").textContent = control ? "you control the robot" : "watching";
    $("role").className = "badge " + (control ? "ok" : "");
    $("take").hidden = control || anyController;
    $("release").hidden = !control;
    for (const id of ["plan", "text", "talk"]) $(id).disabled = !control || (id === "talk" && $("talk").dataset.novoice);
    updateRunButton();
  }

  let frameCount = 0, frameWindowStart = performance.now();
  function onFrame(f) {
    stats.frames += 1; frameCount += 1;
    const now = performance.now();
    if (now - frameWindowStart >= 1000) {
      stats.fps = frameCount * 1000 / (now - frameWindowStart);
      $("fps").textContent = stats.fps.toFixed(1);
      frameCount = 0; frameWindowStart = now;
    }
    if (f.you_control !== state.control || $("role").textContent === "") setRole(f.you_control, f.controller);
    else { $("take").hidden = f.you_control || f.controller; $("release").hidden = !f.you_control; }
    if (f.pose) onPose(f.pose, now);
    onRun(f.run, f.running);
    draw(f.pose);
  }

  function onPose(p, now) {
    $("pose").textContent = `x=${p.x_m.toFixed(2)} m, y=${p.y_m.toFixed(2)} m, ` +
                            `θ=${(p.theta_rad * 180 / Math.PI).toFixed(0)}°, ${p.state}`;
    const last = stats.lastPose;
    if (last && (last.x_m !== p.x_m || last.y_m !== p.y_m || last.theta_rad !== p.theta_rad) &&
        stats.runPressedAt !== null && stats.firstMotionAt === null) {
      stats.firstMotionAt = now;
    }
    stats.lastPose = p;
    const t = state.trail;
    const end = t[t.length - 1];
    if (!end || Math.hypot(p.x_m - end[0], p.y_m - end[1]) >= 0.005) {
      if (end) state.trailLength += Math.hypot(p.x_m - end[0], p.y_m - end[1]);
      t.push([p.x_m, p.y_m]);
      if (t.length > 5000) t.shift();
      $("trail-length").textContent = state.trailLength.toFixed(2);
      $("trail-points").textContent = String(t.length);
    }
  }

  function onRun(run, running) {
    if (!run) return;
    const status = run.status;
    $("run-status").textContent = status;
    $("run-status").dataset.turn = run.turn_id;  // which plan this status is about
    $("run-status").className = "status-" + status;
    $("run-reason").textContent = run.reason ? `(${run.reason})` : "";
    $("current").textContent = run.command || "–";
    $("time-left").textContent = run.time_left_s != null ? `${run.time_left_s.toFixed(1)} s left` : "";
    if (state.plan && state.plan.turn_id === run.turn_id) paintTree(run.nodes || {});
    const key = `${run.turn_id}:${status}`;
    if (key !== state.lastRunStatus) {
      state.lastRunStatus = key;
      if (status !== "RUNNING") refreshHistory();
    }
    updateRunButton(running);
  }

  function paintTree(nodes) {
    let running = null;
    for (const g of document.querySelectorAll("#tree g.node")) {
      const title = g.querySelector("title");
      const st = title ? nodes[title.textContent] : undefined;
      g.classList.remove("st-RUNNING", "st-SUCCESS", "st-FAILURE");
      if (st) g.classList.add("st-" + st);
      if (st === "RUNNING") running = g;  // the last one drawn is the deepest: the command
    }
    if (running && running !== state.followed) { state.followed = running; follow(running); }
  }

  // The tree is drawn as large as the panel allows, but never with labels under MIN_LABEL_PX:
  // a long plan's tree scrolls instead (and follows the running command), and - / + zoom.
  const MIN_LABEL_PX = 12;
  function sizeTree() {
    const svg = document.querySelector("#tree svg");
    if (!svg) return;
    const box = svg.viewBox.baseVal, panel = $("tree").clientWidth || 400;
    const label = Math.max(...Array.from(svg.querySelectorAll("text"),
                                         (t) => parseFloat(t.getAttribute("font-size")) || 0), 1);
    const ptToPx = 4 / 3;  // Graphviz draws in points
    const fit = Math.min(1, panel / (box.width * ptToPx));
    const scale = Math.max(fit, MIN_LABEL_PX / (label * ptToPx)) * stats.treeZoom;
    svg.setAttribute("width", `${box.width * ptToPx * scale}px`);
    svg.setAttribute("height", `${box.height * ptToPx * scale}px`);
    $("zoom-level").textContent = `${Math.round(scale * 100)}%`;
  }
  function follow(node) {
    const tree = $("tree"), a = tree.getBoundingClientRect(), b = node.getBoundingClientRect();
    if (b.left < a.left || b.right > a.right) tree.scrollLeft += (b.left + b.right - a.left - a.right) / 2;
    if (b.top < a.top || b.bottom > a.bottom) tree.scrollTop += (b.top + b.bottom - a.top - a.bottom) / 2;
  }
  $("zoom-out").addEventListener("click", () => { stats.treeZoom = Math.max(0.5, stats.treeZoom / 1.25); sizeTree(); });
  $("zoom-in").addEventListener("click", () => { stats.treeZoom = Math.min(4, stats.treeZoom * 1.25); sizeTree(); });
  window.addEventListener("resize", sizeTree);

  // ---- the canvas ----------------------------------------------------------------------------
  function draw(pose) {
    const c = $("canvas"), g = c.getContext("2d");
    const pts = state.trail.slice();
    if (pose) pts.push([pose.x_m, pose.y_m]);
    let minX = -1, maxX = 1, minY = -1, maxY = 1;
    for (const [x, y] of pts) { minX = Math.min(minX, x - .3); maxX = Math.max(maxX, x + .3);
                                minY = Math.min(minY, y - .3); maxY = Math.max(maxY, y + .3); }
    const span = Math.max(maxX - minX, maxY - minY);
    const scale = c.width / span, cx = (minX + maxX) / 2, cy = (minY + maxY) / 2;
    // x forward = up the screen, y left = left on the screen (the robot's own frame at start).
    const sx = (x, y) => c.width / 2 - (y - cy) * scale, sy = (x, y) => c.height / 2 - (x - cx) * scale;
    g.clearRect(0, 0, c.width, c.height);
    g.strokeStyle = "#e4e4e4"; g.lineWidth = 1;
    for (let m = Math.floor(Math.min(minX, minY)) - 1; m <= Math.ceil(Math.max(maxX, maxY)) + 1; m += 0.5) {
      g.beginPath(); g.moveTo(sx(m, -100), sy(m, -100)); g.lineTo(sx(m, 100), sy(m, 100)); g.stroke();
      g.beginPath(); g.moveTo(sx(-100, m), sy(-100, m)); g.lineTo(sx(100, m), sy(100, m)); g.stroke();
    }
    if (state.trail.length > 1) {
      g.strokeStyle = "#36c"; g.lineWidth = 3; g.beginPath();
      state.trail.forEach(([x, y], i) => (i ? g.lineTo : g.moveTo).call(g, sx(x, y), sy(x, y)));
      g.stroke();
    }
    drawScale(g, c, scale);
    if (!pose) {
      g.fillStyle = "#888"; g.font = "16px sans-serif";
      g.fillText("no pose from this backend", 20, 30);
      return;
    }
    const px = sx(pose.x_m, pose.y_m), py = sy(pose.x_m, pose.y_m);
    const heading = pose.theta_rad;
    g.save(); g.translate(px, py); g.rotate(-heading);
    g.fillStyle = pose.colour || "#888";  // the commands config's colour for the state
    g.beginPath(); g.moveTo(0, -18); g.lineTo(11, 12); g.lineTo(0, 6); g.lineTo(-11, 12); g.closePath(); g.fill();
    g.restore();
    g.fillStyle = "#333"; g.font = "13px sans-serif"; g.fillText(pose.state, px + 14, py - 10);
  }

  // A scale bar in metres, bottom left: the longest of 1-2-5 steps that fits in a fifth of the canvas.
  function drawScale(g, c, pxPerM) {
    let metres = 0.05;
    for (const m of [0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50]) if (m * pxPerM <= c.width / 5) metres = m;
    const px = metres * pxPerM, x0 = 12, y0 = c.height - 14;
    g.strokeStyle = "#222"; g.lineWidth = 3; g.beginPath();
    g.moveTo(x0, y0 - 6); g.lineTo(x0, y0); g.lineTo(x0 + px, y0); g.lineTo(x0 + px, y0 - 6); g.stroke();
    const label = metres < 1 ? `${Math.round(metres * 100)} cm` : `${metres} m`;
    g.fillStyle = "#222"; g.font = "13px sans-serif"; g.fillText(label, x0 + px + 6, y0);
    g.fillStyle = "#888"; g.fillText("grid 0.5 m", c.width - 80, y0);
    stats.scaleBar = { metres, px, pxPerM, x0, y0, label };
  }

  // ---- planning and running ------------------------------------------------------------------
  function showPlan(p) {
    state.plan = p;
    $("commands").dataset.turn = p.turn_id;
    const tr = p.transcript;
    $("transcript").textContent = tr ? `“${tr.text}” (confidence ${Number(tr.confidence).toFixed(2)})`
                                     : (p.text != null ? `typed: “${p.text}”` : "–");
    $("raw").textContent = p.raw == null ? "–" : (p.raw.trim() ? p.raw : "(empty)");
    $("commands").textContent = (p.commands || []).join(", ") || "–";
    $("reason").textContent = p.reason || p.error || "–";
    $("verified").textContent = p.input === "replay" ? "a replay from the history: confirm it"
      : p.verified === true ? "verified rule reading" : p.verified === false ? "NOT verified (language model)" : "–";
    $("confirm-note").hidden = !(p.runnable && p.needs_confirmation);
    const tree = $("tree");
    state.followed = null;
    if (p.svg) { tree.innerHTML = p.svg; sizeTree(); }  // our own Graphviz output: labels are allowed command names
    else { tree.textContent = ""; const pre = document.createElement("pre"); pre.textContent = p.dot || ""; tree.appendChild(pre); }
    updateRunButton();
    if (!p.runnable) say(p.reason || p.error || "refused", true);
  }

  function updateRunButton(running) {
    const p = state.plan;
    const isRunning = running !== undefined ? running : $("run-status").textContent === "RUNNING";
    $("run").disabled = !(state.control && p && p.runnable && !p.ran && !isRunning);
  }

  async function planned(result) {
    showPlan(result.plan);
    if (result.run) { result.plan.ran = true; stats.runPressedAt = performance.now(); stats.firstMotionAt = null;
                      say(`running ${result.plan.commands.join(", ")} (verified, run without asking)`); }
    else if (result.run_error) say(result.run_error, true);
    else if (result.plan.runnable) say(result.plan.needs_confirmation ? "check the plan, then press Run" : "press Run to run the plan");
    updateRunButton();
    refreshHistory();
  }

  $("say").addEventListener("submit", async (event) => {
    event.preventDefault();
    const text = $("text").value;
    say("planning…");
    try { await planned(await api("api/plan", { text, auto_run: $("autorun").checked })); }
    catch (e) { say(e.message, true); }
  });

  $("run").addEventListener("click", async () => {
    const p = state.plan;
    if (!p) return;
    stats.runPressedAt = performance.now(); stats.firstMotionAt = null;
    try { await api("api/run", { turn_id: p.turn_id }); p.ran = true; updateRunButton(true);
          say(`running ${p.commands.join(", ")}`); }
    catch (e) { say(e.message, true); }
  });

  function stop() {
    stats.stopSentAt = performance.now();
    $("stop").classList.add("pressed"); setTimeout(() => $("stop").classList.remove("pressed"), 200);
    if (state.ws && state.ws.readyState === 1) state.ws.send('{"type":"stop"}');
    else api("api/stop", {}).catch((e) => say(e.message, true));
    say("STOP sent");
  }
  $("stop").addEventListener("click", stop);
  $("take").addEventListener("click", () => { if (state.ws) state.ws.send('{"type":"take"}'); });
  $("release").addEventListener("click", () => { if (state.ws) state.ws.send('{"type":"release"}'); });
  $("clear-trail").addEventListener("click", () => { state.trail = []; state.trailLength = 0;
    $("trail-length").textContent = "0.00"; $("trail-points").textContent = "0"; });

  // ---- push to talk --------------------------------------------------------------------------
  async function startTalking() {
    if (state.recorder || !state.control || $("talk").disabled) return;
    if (!navigator.mediaDevices || !window.MediaRecorder) {
      say("this browser cannot record here (the microphone needs http://127.0.0.1 or https): type instead", true);
      return;
    }
    let stream;
    state.recorder = "starting";
    try { stream = await navigator.mediaDevices.getUserMedia({ audio: true }); }
    catch (e) { state.recorder = null; say(`no microphone (${e.name}): allow it in the browser, or type`, true); return; }
    const type = MediaRecorder.isTypeSupported("audio/webm;codecs=opus") ? "audio/webm;codecs=opus" : "";
    const recorder = new MediaRecorder(stream, type ? { mimeType: type } : {});
    const chunks = [];
    recorder.ondataavailable = (e) => { if (e.data.size) chunks.push(e.data); };
    recorder.onstop = async () => {
      stream.getTracks().forEach((t) => t.stop());
      $("talk").classList.remove("recording");
      const blob = new Blob(chunks, { type: recorder.mimeType || "audio/webm" });
      say("transcribing…");
      try {
        const kind = (blob.type || "audio/webm").split(";")[0];
        await planned(await api(`api/audio?auto_run=${$("autorun").checked ? 1 : 0}`, blob, kind));
      } catch (e) { say(e.message, true); }
    };
    state.recorder = recorder;
    recorder.start();
    $("talk").classList.add("recording");
    say("listening… release to send");
    state.recordTimer = setTimeout(stopTalking, 10000);  // one command, not a speech
    if (state.releasedEarly) { state.releasedEarly = false; stopTalking(); }
  }
  function stopTalking() {
    clearTimeout(state.recordTimer);
    const r = state.recorder;
    if (r === "starting") { state.releasedEarly = true; return; }
    state.recorder = null;
    if (r && r.state === "recording") r.stop();
  }
  $("talk").addEventListener("pointerdown", (e) => { e.preventDefault(); startTalking(); });
  $("talk").addEventListener("pointerup", stopTalking);
  $("talk").addEventListener("pointerleave", () => { if (state.recorder) stopTalking(); });

  document.addEventListener("keydown", (e) => {
    if (e.key === "Escape") { e.preventDefault(); stop(); return; }
    const typing = document.activeElement && ["INPUT", "TEXTAREA"].includes(document.activeElement.tagName) &&
                   document.activeElement.type !== "checkbox";
    if (e.code === "Space" && !typing) { e.preventDefault(); if (!e.repeat) startTalking(); }
  });
  document.addEventListener("keyup", (e) => {
    const typing = document.activeElement && document.activeElement.tagName === "INPUT" &&
                   document.activeElement.type !== "checkbox";
    if (e.code === "Space" && !typing) { e.preventDefault(); stopTalking(); }
  });

  // ---- history -------------------------------------------------------------------------------
  async function refreshHistory() {
    let data;
    try { data = await api("api/history"); } catch (e) { return; }
    const list = $("history");
    list.textContent = "";
    for (const h of data.history.slice().reverse()) {
      const li = document.createElement("li");
      li.dataset.index = h.index;
      const time = (h.time || "").slice(11, 19);
      li.textContent = `${time} ${h.text != null ? "“" + h.text + "”" : "(" + h.input + ")"} → ` +
                       `${(h.commands || []).join(", ") || "nothing"} `;
      const st = document.createElement("b");
      st.textContent = h.status || "?"; st.className = "status-" + h.status;
      li.appendChild(st);
      li.title = "click to load this plan again (you confirm with Run)";
      li.addEventListener("click", async () => {
        try { const r = await api("api/replay", { index: h.index }); showPlan(r.plan);
              say("replay: check the plan, then press Run"); }
        catch (e) { say(e.message, true); }
      });
      list.appendChild(li);
    }
  }

  setRole(false, true);
  connect();
  refreshHistory();
})();
