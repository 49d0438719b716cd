// The replay viewer: every `.replay` element of the page holds its data in a
// <script type="application/json"> child and gets a map, the wiring, a timeline and a
// transitions table. No network, no build step: this file is inlined into the page.
(function () {
  "use strict";
  var SVG = "http://www.w3.org/2000/svg";
  var PALETTE = ["#0072B2", "#E69F00", "#009E73", "#D55E00", "#56B4E9", "#CC79A7", "#F0E442", "#000000"];
  var DASHES = ["", "6 3", "2 2", "8 3 2 3"];
  var BIN_COLOURS = ["#D55E00", "#E69F00", "#F0E442", "#009E73", "#56B4E9", "#0072B2", "#CC79A7", "#000000"];

  function element(tag, attributes, parent) {
    var node = document.createElementNS(SVG, tag);
    for (var key in attributes) node.setAttribute(key, attributes[key]);
    if (parent) parent.appendChild(node);
    return node;
  }
  function html(tag, attributes, parent, text) {
    var node = document.createElement(tag);
    for (var key in attributes) node.setAttribute(key, attributes[key]);
    if (text !== undefined) node.textContent = text;
    if (parent) parent.appendChild(node);
    return node;
  }
  function behaviorStyle(index, count) {
    if (index < 0 || index >= count) return { colour: "#999999", dash: "" };
    return { colour: PALETTE[index % PALETTE.length], dash: DASHES[Math.floor(index / PALETTE.length) % DASHES.length] };
  }
  function degrees(value) { return value * Math.PI / 180; }

  // One arm: its map, wiring, readout and transitions, drawn at a given trial and step.
  function Arm(data, container) {
    this.data = data;
    var panel = html("div", { "class": "arm" }, container);
    html("h3", {}, panel, data.title);
    var views = html("div", { "class": "views" }, panel);
    var width = data.arena[0], height = data.arena[1];
    var pad = Math.max(width, height) * 0.02;
    this.svg = element("svg", {
      "class": "map", viewBox: (-pad) + " " + (-pad) + " " + (width + 2 * pad) + " " + (height + 2 * pad),
      preserveAspectRatio: "xMidYMid meet", role: "img", "aria-label": "map of " + data.world
    }, views);
    // World y points up: one group flips it.
    var world = element("g", { transform: "translate(0," + height + ") scale(1,-1)" }, this.svg);
    element("rect", { x: 0, y: 0, width: width, height: height, fill: "#f7f5ef", stroke: "#333", "stroke-width": pad / 3 }, world);
    data.obstacles.forEach(function (o) {
      element("rect", { x: o[0], y: o[1], width: o[2] - o[0], height: o[3] - o[1], fill: "#8a8f98", stroke: "#555", "stroke-width": 0.5 }, world);
    });
    this.trailLayer = element("g", { fill: "none", "stroke-width": Math.max(width, height) / 400, "stroke-linejoin": "round" }, world);
    this.boxLayer = element("g", {}, world);
    this.sensorLayer = element("g", {}, world);
    this.robot = element("g", {}, world);
    element("circle", { cx: 0, cy: 0, r: data.sensors.radius, fill: "#ffffff", "fill-opacity": 0.85, stroke: "#222", "stroke-width": 1 }, this.robot);
    element("line", { x1: 0, y1: 0, x2: data.sensors.radius * 1.5, y2: 0, stroke: "#222", "stroke-width": 1.5 }, this.robot);
    this.bumpMark = element("circle", { cx: 0, cy: 0, r: data.sensors.radius * 1.15, fill: "none", stroke: "#D55E00", "stroke-width": 2, visibility: "hidden" }, this.robot);

    var side = html("div", { "class": "side" }, views);
    var wiring = html("div", { "class": "wiring" }, side);
    wiring.innerHTML = data.wiring_svg;
    this.wiringNodes = wiring.querySelectorAll("[data-behavior]");
    var table = html("table", { "class": "readout" }, side);
    this.fields = {};
    var self = this;
    [["step", "move"], ["behavior", "behavior in control"], ["reason", "why"], ["action", "action"],
     ["reward", "reward"], ["bump", "BUMP"], ["stuck", "STUCK"], ["sonar", "sonar bins"], ["pose", "pose"]].forEach(function (row) {
      var tr = html("tr", {}, table);
      html("th", {}, tr, row[1]);
      self.fields[row[0]] = html("td", { "data-field": row[0] }, tr);
    });
    var legend = html("div", { "class": "legend" }, side);
    data.behaviors.forEach(function (name, index) {
      var style = behaviorStyle(index, data.behaviors.length);
      var item = html("span", {}, legend);
      var swatch = html("span", { "class": "swatch" }, item);
      swatch.style.background = style.colour;
      item.appendChild(document.createTextNode(name));
    });
    html("h4", {}, panel, "Transitions");
    this.transitions = html("table", { "class": "transitions" }, panel);
  }

  Arm.prototype.trial = function (number) {
    return this.data.trials[Math.min(number, this.data.trials.length - 1)];
  };

  // The trial's path as polylines, one per run of moves under one behavior, up to `step`.
  Arm.prototype.drawTrail = function (trial, step) {
    while (this.trailLayer.firstChild) this.trailLayer.removeChild(this.trailLayer.firstChild);
    var count = this.data.behaviors.length;
    var start = 0;
    while (start < step) {
      var key = trial.active[start];
      var end = start + 1;
      while (end < step && trial.active[end] === key) end++;
      var points = [];
      for (var i = start; i <= end; i++) points.push(trial.x[i] + "," + trial.y[i]);
      var style = behaviorStyle(key, count);
      element("polyline", { points: points.join(" "), stroke: style.colour, "stroke-dasharray": style.dash, "stroke-opacity": 0.9 }, this.trailLayer);
      start = end;
    }
  };

  Arm.prototype.drawBoxes = function (trial, step) {
    while (this.boxLayer.firstChild) this.boxLayer.removeChild(this.boxLayer.firstChild);
    var boxes = trial.box_starts.map(function (b) { return [b[0], b[1]]; });
    trial.pushes.forEach(function (push) { if (push[0] < step) boxes[push[1]] = [push[2], push[3]]; });
    var half = this.data.box_size / 2, layer = this.boxLayer, size = this.data.box_size;
    boxes.forEach(function (b) {
      element("rect", { x: b[0] - half, y: b[1] - half, width: size, height: size, fill: "#d9a05b", stroke: "#7a4a10", "stroke-width": 0.6 }, layer);
    });
    return boxes;
  };

  // The sonar cones at a pose, each filled with the colour of the bin it reads.
  Arm.prototype.drawSensors = function (trial, step) {
    while (this.sensorLayer.firstChild) this.sensorLayer.removeChild(this.sensorLayer.firstChild);
    var sensors = this.data.sensors, percept = trial.p[step];
    var x = trial.x[step], y = trial.y[step], heading = trial.h[step];
    var reach = sensors.bins.length ? sensors.bins[sensors.bins.length - 1][2] : 30;
    var readings = [];
    for (var unit = 0; unit < sensors.units.length; unit++) {
      var mount = heading + degrees(sensors.units[unit][0]);
      var facing = heading + degrees(sensors.units[unit][1]);
      var ax = x + sensors.radius * Math.cos(mount), ay = y + sensors.radius * Math.sin(mount);
      var half = degrees(sensors.cone) / 2;
      var bin = -1;
      for (var b = 0; b < sensors.unit_bits[unit].length; b++) {
        if (percept & (1 << sensors.unit_bits[unit][b])) { bin = b; break; }
      }
      readings.push(bin < 0 ? "-" : sensors.bins[bin][0]);
      var range = bin < 0 ? reach : sensors.bins[bin][2];
      var points = [ax + "," + ay];
      for (var k = 0; k <= 6; k++) {
        var angle = facing - half + 2 * half * k / 6;
        points.push((ax + range * Math.cos(angle)) + "," + (ay + range * Math.sin(angle)));
      }
      element("polygon", {
        points: points.join(" "), fill: bin < 0 ? "#bbbbbb" : BIN_COLOURS[bin % BIN_COLOURS.length],
        "fill-opacity": bin < 0 ? 0.12 : 0.4, stroke: "#777", "stroke-width": 0.3, "data-unit": unit, "data-bin": bin
      }, this.sensorLayer);
    }
    return readings;
  };

  Arm.prototype.show = function (trialNumber, step) {
    var data = this.data, trial = this.trial(trialNumber);
    var moves = trial.act.length;
    step = Math.max(0, Math.min(step, moves));
    this.drawTrail(trial, step);
    this.drawBoxes(trial, step);
    var readings = this.drawSensors(trial, step);
    this.robot.setAttribute("transform", "translate(" + trial.x[step] + "," + trial.y[step] + ") rotate(" + (trial.h[step] * 180 / Math.PI) + ")");
    var percept = trial.p[step];
    var bump = (percept >> data.sensors.bump) & 1, stuck = (percept >> data.sensors.stuck) & 1;
    this.bumpMark.setAttribute("visibility", bump ? "visible" : "hidden");
    // The move that led to this pose: step k shows move k (from 1).
    var move = step - 1;
    var active = move >= 0 ? trial.active[move] : -1;
    var shown = {
      step: step, moves: moves,
      behavior: active >= 0 && active < data.behaviors.length ? data.behaviors[active] : (move >= 0 ? "none (forward)" : "-"),
      reason: move >= 0 && trial.why[move] >= 0 && trial.why[move] < data.reasons.length ? data.reasons[trial.why[move]] : "-",
      action: move >= 0 ? data.actions[trial.act[move]] + (trial.stall[move] ? " (random: stall limit)" : "") : "-",
      reward: move >= 0 && trial.r[move] !== null ? String(trial.r[move]) : "-",
      bump: bump ? "on" : "off", stuck: stuck ? "on" : "off",
      sonar: readings.join(" "),
      pose: trial.x[step].toFixed(1) + ", " + trial.y[step].toFixed(1) + " " + data.unit_label + ", " + (trial.h[step] * 180 / Math.PI).toFixed(0) + " deg"
    };
    this.fields.step.textContent = step + " of " + moves;
    for (var key in shown) if (key !== "step" && key !== "moves" && this.fields[key]) this.fields[key].textContent = shown[key];
    for (var i = 0; i < this.wiringNodes.length; i++) {
      var node = this.wiringNodes[i];
      node.classList.toggle("lit", Number(node.getAttribute("data-behavior")) === active);
    }
    this.shown = shown;
    return shown;
  };

  // Which behavior took over when, and why: one row per change of the behavior in control.
  Arm.prototype.listTransitions = function (trialNumber, jump) {
    var data = this.data, trial = this.trial(trialNumber), table = this.transitions;
    while (table.firstChild) table.removeChild(table.firstChild);
    var head = html("tr", {}, table);
    ["move", "from", "to", "why"].forEach(function (name) { html("th", {}, head, name); });
    var previous = null, rows = 0;
    for (var move = 0; move < trial.active.length && rows < 500; move++) {
      if (trial.active[move] === previous) continue;
      var name = function (index) { return index === null ? "-" : (index >= 0 && index < data.behaviors.length ? data.behaviors[index] : "none"); };
      var tr = html("tr", { "data-move": move + 1 }, table);
      html("td", {}, tr, String(move + 1));
      html("td", {}, tr, name(previous));
      html("td", {}, tr, name(trial.active[move]));
      html("td", {}, tr, trial.why[move] >= 0 && trial.why[move] < data.reasons.length ? data.reasons[trial.why[move]] : "no behavior wanted control");
      tr.addEventListener("click", (function (target) { return function () { jump(target); }; })(move + 1));
      previous = trial.active[move];
      rows++;
    }
  };

  function Replay(root) {
    var arms = JSON.parse(root.querySelector("script[type='application/json']").textContent);
    var controls = html("div", { "class": "controls" }, root);
    var trialSelect = html("select", { "aria-label": "trial", "data-control": "trial" }, controls);
    var trials = Math.max.apply(null, arms.map(function (arm) { return arm.trials.length; }));
    for (var t = 0; t < trials; t++) html("option", { value: t }, trialSelect, "trial " + (t + 1));
    var playButton = html("button", { type: "button", "data-control": "play" }, controls, "play");
    var speed = html("select", { "aria-label": "speed", "data-control": "speed" }, controls);
    [1, 5, 20, 100].forEach(function (value) { html("option", { value: value }, speed, value + " moves/frame"); });
    var slider = html("input", { type: "range", min: 0, max: 0, value: 0, "aria-label": "move", "data-control": "scrub" }, controls);
    var number = html("input", { type: "number", min: 0, value: 0, "aria-label": "move number", "data-control": "step" }, controls);
    var body = html("div", { "class": "arms" }, root);
    var views = arms.map(function (data) { return new Arm(data, body); });
    var state = { trial: 0, step: 0, timer: null };
    var self = this;
    function moves() { return Math.max.apply(null, views.map(function (view) { return view.trial(state.trial).act.length; })); }
    function render() {
      slider.max = moves(); number.max = moves();
      slider.value = state.step; number.value = state.step;
      self.shown = views.map(function (view) { return view.show(state.trial, state.step); });
    }
    this.setStep = function (step) { state.step = Math.max(0, Math.min(Number(step) || 0, moves())); render(); return self.shown; };
    this.setTrial = function (trial) {
      state.trial = Math.max(0, Math.min(Number(trial) || 0, trials - 1));
      trialSelect.value = state.trial;
      views.forEach(function (view) { view.listTransitions(state.trial, self.setStep); });
      state.step = 0; render();
    };
    this.pause = function () { if (state.timer) clearInterval(state.timer); state.timer = null; playButton.textContent = "play"; };
    this.play = function () {
      if (state.timer) return;
      if (state.step >= moves()) state.step = 0;
      playButton.textContent = "pause";
      state.timer = setInterval(function () {
        state.step = Math.min(state.step + Number(speed.value), moves());
        render();
        if (state.step >= moves()) self.pause();
      }, 50);
    };
    this.playing = function () { return state.timer !== null; };
    this.position = function () { return { trial: state.trial, step: state.step }; };
    playButton.addEventListener("click", function () { if (state.timer) self.pause(); else self.play(); });
    slider.addEventListener("input", function () { self.setStep(slider.value); });
    number.addEventListener("change", function () { self.setStep(number.value); });
    trialSelect.addEventListener("change", function () { self.setTrial(trialSelect.value); });
    this.setTrial(0);
  }

  function start() {
    window.subsumeReplays = [];
    var roots = document.querySelectorAll(".replay");
    for (var i = 0; i < roots.length; i++) window.subsumeReplays.push(new Replay(roots[i]));
  }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start); else start();
})();
