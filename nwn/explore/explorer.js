// nwn explore: the circuit as nested boxes (instance > group > unit), drawn from the JSON data
// block of the page. Every text of the data is set with textContent or setAttribute, never
// parsed as markup. Positions come computed from Python; expanding a group moves everything
// right of it right and everything below it down by the group's extra size, which keeps all
// boxes apart. Collapsed connections are summed as nwn_dsl.views.collapse_groups sums them.
(function () {
  "use strict";
  var NS = "http://www.w3.org/2000/svg";
  var data = JSON.parse(document.getElementById("nwn-explorer-data").textContent);
  var units = data.units, groups = data.groups, edges = data.edges, statements = data.statements;
  var GW = data.sizes.group[0], GH = data.sizes.group[1], R = 11, AUTO_EXPAND = 12, MAX_HITS = 400;
  var PAD = 12, TITLE = 22;

  var byName = new Map();
  units.forEach(function (u, i) { byName.set(u.name, i); });
  var groupByKey = new Map();
  groups.forEach(function (g, i) { groupByKey.set(g.key, i); });
  var inputs = units.map(function () { return []; });
  var outputs = units.map(function () { return []; });
  edges.forEach(function (e, i) { outputs[e.from].push(i); inputs[e.to].push(i); });
  var hasChanges = data.changes.items.length > 0;
  var moduleOf = new Map(data.instances.map(function (inst) { return [inst.name, inst.module]; }));

  var state = { expanded: new Set(), auto: new Set(), selected: null, selectedGroup: null, hits: [],
                hitSet: new Set(), changedOnly: false };
  var svg = document.getElementById("canvas");
  var view = null;
  var placed = null;

  // ------------------------------------------------------------------ small DOM helpers

  function svgEl(tag, attrs, parent, text) {
    var e = document.createElementNS(NS, tag);
    for (var k in attrs) { if (attrs[k] !== null && attrs[k] !== undefined) e.setAttribute(k, String(attrs[k])); }
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }

  function htmlEl(tag, parent, text, cls) {
    var e = document.createElement(tag);
    if (text !== undefined && text !== null) e.textContent = text;
    if (cls) e.className = cls;
    if (parent) parent.appendChild(e);
    return e;
  }

  function clear(e) { while (e.firstChild) e.removeChild(e.firstChild); }

  function number(x) {
    if (x === null || x === undefined) return "";
    var s = Number(x).toPrecision(4);
    return String(Number(s));
  }

  function unitTitle(u) {
    return u.label + (u.ref !== null && u.ref !== undefined ? " (" + u.ref + ")" : "");
  }

  function groupTitle(g) { return g.name || "ungrouped"; }

  // ------------------------------------------------------------------ what is shown

  function visibleUnits() {
    if (!state.changedOnly) return null;
    var keep = new Set();
    units.forEach(function (u, i) { if (u.changed) keep.add(i); });
    return keep;
  }

  function expandedGroups(keep) {
    var all = new Set(state.expanded);
    state.auto.forEach(function (g) { all.add(g); });
    if (keep) keep.forEach(function (i) { all.add(units[i].group); });
    return all;
  }

  // ------------------------------------------------------------------ geometry

  function place(expanded, keep) {
    var grown = [];
    expanded.forEach(function (gi) {
      var g = groups[gi];
      grown.push([g.x, g.y, Math.max(0, g.w - GW), Math.max(0, g.h - GH)]);
    });
    function shift(v, axis) {
      var s = 0;
      for (var k = 0; k < grown.length; k++) {
        var c = grown[k][axis], extra = grown[k][axis + 2];
        if (v > c) s += extra; else if (v === c) s += extra / 2;
      }
      return s;
    }
    var boxes = groups.map(function (g, gi) {
      var open = expanded.has(gi);
      var w = open ? Math.max(g.w, GW) : GW, h = open ? Math.max(g.h, GH) : GH;
      var cx = g.x + shift(g.x, 0), cy = g.y + shift(g.y, 1);
      var shown = !keep || g.units.some(function (i) { return keep.has(i); });
      return { x: cx - w / 2, y: cy - h / 2, w: w, h: h, cx: cx, cy: cy, open: open, shown: shown };
    });
    var where = units.map(function (u) {
      var b = boxes[u.group];
      if (!b.open) return null;
      return { x: b.x + u.x, y: b.y + u.y };
    });
    var instances = new Map();
    groups.forEach(function (g, gi) {
      var b = boxes[gi];
      if (!b.shown) return;
      var box = instances.get(g.instance);
      if (!box) { box = { x0: Infinity, y0: Infinity, x1: -Infinity, y1: -Infinity }; instances.set(g.instance, box); }
      box.x0 = Math.min(box.x0, b.x); box.y0 = Math.min(box.y0, b.y);
      box.x1 = Math.max(box.x1, b.x + b.w); box.y1 = Math.max(box.y1, b.y + b.h);
    });
    return { boxes: boxes, where: where, instances: instances };
  }

  function endpoint(i, p) {
    var u = units[i];
    if (p.where[i]) return { kind: "u", id: i, x: p.where[i].x, y: p.where[i].y };
    var b = p.boxes[u.group];
    return { kind: "g", id: u.group, x: b.cx, y: b.cy, w: b.w, h: b.h };
  }

  function trim(from, to) {
    // the point where the line from the centre of `from` towards `to` leaves `from`'s shape
    var dx = to.x - from.x, dy = to.y - from.y, len = Math.hypot(dx, dy) || 1;
    if (from.kind === "u") return [from.x + dx / len * (R + 1), from.y + dy / len * (R + 1)];
    var tx = dx === 0 ? Infinity : (from.w / 2) / Math.abs(dx);
    var ty = dy === 0 ? Infinity : (from.h / 2) / Math.abs(dy);
    var t = Math.min(tx, ty, 1);
    return [from.x + dx * t, from.y + dy * t];
  }

  // ------------------------------------------------------------------ connections shown

  function connections(p, keep) {
    var drawn = new Map();
    edges.forEach(function (e, i) {
      if (keep && !(keep.has(e.from) && keep.has(e.to))) return;
      var a = endpoint(e.from, p), b = endpoint(e.to, p);
      if (a.kind === "g" && b.kind === "g" && a.id === b.id) return;
      var single = a.kind === "u" && b.kind === "u";
      if (!single && e.twin) return;
      var key = single ? "e" + i : a.kind + a.id + ">" + b.kind + b.id + "|" + e.kind + "|" + (e.sign || "");
      var c = drawn.get(key);
      if (!c) {
        c = { a: a, b: b, kind: e.kind, sign: e.sign, single: single, members: [], weight: 0, modulated: 0 };
        drawn.set(key, c);
      }
      c.members.push(i);
      if (typeof e.weight === "number") c.weight += e.weight; else c.modulated += 1;
    });
    drawn.forEach(function (c) {
      var marks = c.members.map(function (i) { return edges[i].mark; });
      var marked = marks.filter(function (m) { return m; });
      if (!marked.length) c.mark = null;
      else if (marked.length === marks.length && marked.every(function (m) { return m === marked[0]; }) &&
               (marked[0] === "added" || marked[0] === "removed")) c.mark = marked[0];
      else c.mark = "changed";
    });
    return drawn;
  }

  function connectionLabel(c) {
    if (c.single) return edges[c.members[0]].text;
    var prefix = c.kind === "injection" ? "Σ×" : "Σ";
    return prefix + number(c.weight) + " (" + c.members.length + ")" +
      (c.modulated ? " +" + c.modulated + " modulated" : "");
  }

  function endpointName(x) { return x.kind === "u" ? units[x.id].name : groups[x.id].key; }

  // ------------------------------------------------------------------ drawing

  function defs() {
    var d = svgEl("defs", {}, svg);
    // markers in page units, so that a thick (marked) line keeps a normal arrowhead
    var m = svgEl("marker", { id: "m-exc", viewBox: "0 0 10 10", refX: 9, refY: 5, markerWidth: 8, markerHeight: 8,
                              markerUnits: "userSpaceOnUse", orient: "auto-start-reverse" }, d);
    svgEl("path", { d: "M0,0 L10,5 L0,10 z", "class": "marker-exc" }, m);
    m = svgEl("marker", { id: "m-inh", viewBox: "0 0 10 10", refX: 5, refY: 5, markerWidth: 6, markerHeight: 6,
                          markerUnits: "userSpaceOnUse" }, d);
    svgEl("circle", { cx: 5, cy: 5, r: 4, "class": "marker-inh" }, m);
    m = svgEl("marker", { id: "m-inj", viewBox: "0 0 10 10", refX: 9, refY: 5, markerWidth: 8, markerHeight: 8,
                          markerUnits: "userSpaceOnUse", orient: "auto-start-reverse" }, d);
    svgEl("path", { d: "M0,0 L10,5 L0,10 L3,5 z", "class": "marker-inj" }, m);
  }

  function markClass(mark) { return mark ? " mark-" + mark : ""; }

  function render() {
    var keep = visibleUnits();
    var expanded = expandedGroups(keep);
    var p = place(expanded, keep);
    placed = p;
    clear(svg);
    defs();
    var focused = state.selected !== null || state.selectedGroup !== null;
    var root = svgEl("g", { id: "world", "class": focused ? "focused" : null }, svg);
    var layerInstances = svgEl("g", {}, root), layerGroups = svgEl("g", {}, root), layerEdges = svgEl("g", {}, root);
    var layerNodes = svgEl("g", {}, root), layerLabels = svgEl("g", {}, root);

    data.instances.forEach(function (inst) {
      var box = p.instances.get(inst.name);
      if (!box) return;
      var g = svgEl("g", { "class": "instance", "data-instance": inst.name }, layerInstances);
      svgEl("rect", { x: box.x0 - PAD, y: box.y0 - TITLE - 6, width: box.x1 - box.x0 + 2 * PAD,
                      height: box.y1 - box.y0 + TITLE + 6 + PAD }, g);
      svgEl("text", { x: box.x0 - PAD + 8, y: box.y0 - 12 },
            g, (inst.name || "global units") + (inst.module ? "  (module " + inst.module + ")" : ""));
    });

    var near = new Set();
    var selectedGroup = state.selectedGroup;
    var conns = connections(p, keep);
    conns.forEach(function (c) {
      var ends = c.members.some(function (i) {
        return state.selected !== null && (edges[i].from === state.selected || edges[i].to === state.selected);
      }) || (selectedGroup !== null && ((c.a.kind === "g" && c.a.id === selectedGroup) ||
                                        (c.b.kind === "g" && c.b.id === selectedGroup)));
      var s = trim(c.a, c.b), t = trim(c.b, c.a);
      var cls = "edge " + (c.kind === "injection" ? "injection" : (c.sign || "excitatory")) +
        (c.single ? "" : " summed") + (c.single && edges[c.members[0]].twin ? " twin" : "") + markClass(c.mark) +
        (ends ? " near" : "");
      var marker = c.kind === "injection" ? "m-inj" : (c.sign === "inhibitory" ? "m-inh" : "m-exc");
      var line = svgEl("line", { x1: s[0], y1: s[1], x2: t[0], y2: t[1], "class": cls,
                                 "marker-end": "url(#" + marker + ")",
                                 "data-from": endpointName(c.a), "data-to": endpointName(c.b) }, layerEdges);
      if (c.mark) line.setAttribute("data-mark", c.mark);
      svgEl("title", {}, line, endpointName(c.a) + " → " + endpointName(c.b) + ": " + connectionLabel(c));
      if (ends) {
        near.add(c.a.kind === "u" ? "u" + c.a.id : "g" + c.a.id);
        near.add(c.b.kind === "u" ? "u" + c.b.id : "g" + c.b.id);
        svgEl("text", { x: (s[0] + t[0]) / 2, y: (s[1] + t[1]) / 2 - 2, "text-anchor": "middle",
                        "class": "edge-label" }, layerLabels, connectionLabel(c));
      }
    });

    groups.forEach(function (g, gi) {
      var b = p.boxes[gi];
      if (!b.shown) return;
      var hits = 0;
      g.units.forEach(function (i) { if (state.hitSet.has(i)) hits += 1; });
      var cls = "group " + (b.open ? "expanded" : "collapsed") + markClass(g.mark) +
        (hits && !b.open ? " has-hit" : "") + (selectedGroup === gi ? " selected" : "");
      var el = svgEl("g", { "class": cls, "data-group": g.key }, b.open ? layerGroups : layerNodes);
      if (g.mark) el.setAttribute("data-mark", g.mark);
      svgEl("rect", { x: b.x, y: b.y, width: b.w, height: b.h, fill: b.open ? null : g.colour }, el);
      if (b.open) {
        svgEl("text", { x: b.x + 8, y: b.y + 15 }, el, "▾ " + groupTitle(g));
      } else {
        svgEl("text", { x: b.cx, y: b.cy - 2, "text-anchor": "middle" }, el, groupTitle(g));
        svgEl("text", { x: b.cx, y: b.cy + 12, "text-anchor": "middle", "class": "count" }, el,
              g.units.length + (g.units.length === 1 ? " unit" : " units"));
        if (hits) svgEl("text", { x: b.x + b.w - 4, y: b.y + 11, "text-anchor": "end", "class": "badge" }, el,
                        String(hits));
      }
      svgEl("title", {}, el, (g.instance ? g.instance + " · " : "") + groupTitle(g) + ": " + g.units.length +
            " units (click to " + (b.open ? "close" : "open") + ")");
    });

    units.forEach(function (u, i) {
      var at = p.where[i];
      if (!at || (keep && !keep.has(i))) return;
      var cls = "unit" + markClass(u.mark) + (state.hitSet.has(i) ? " hit" : "") +
        (state.selected === i ? " selected" : "");
      var el = svgEl("g", { "class": cls, "data-unit": u.name, transform: "translate(" + at.x + "," + at.y + ")" },
                     layerNodes);
      if (u.mark) el.setAttribute("data-mark", u.mark);
      svgEl("circle", { r: R, fill: u.colour }, el);
      if (u.ref !== null && u.ref !== undefined) svgEl("text", { y: 3, "text-anchor": "middle", "class": "ref" }, el,
                                                       String(u.ref));
      svgEl("text", { y: R + 10, "text-anchor": "middle" }, el, u.label.length > 16 ? u.label.slice(0, 15) + "…" : u.label);
      svgEl("title", {}, el, u.name + " — " + unitTitle(u));
    });
    status(expanded);
  }

  function status(expanded) {
    var text = units.length + " units in " + groups.length + " groups; " + expanded.size + " open";
    if (hasChanges) text += "; overlays: " + data.changes.summary;
    document.getElementById("status").textContent = text;
  }

  // ------------------------------------------------------------------ view box: fit, pan, zoom

  function contentBox() {
    var x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    placed.instances.forEach(function (b) {
      x0 = Math.min(x0, b.x0); y0 = Math.min(y0, b.y0); x1 = Math.max(x1, b.x1); y1 = Math.max(y1, b.y1);
    });
    if (x0 === Infinity) return { x: 0, y: 0, w: 100, h: 100 };
    return { x: x0 - 40, y: y0 - 50, w: x1 - x0 + 80, h: y1 - y0 + 90 };
  }

  function setView(v) {
    view = v;
    svg.setAttribute("viewBox", v.x + " " + v.y + " " + v.w + " " + v.h);
  }

  function fit() { setView(contentBox()); }

  function centreOn(x, y, width) {
    var box = svg.getBoundingClientRect();
    var w = Math.max(width, 200), h = w * (box.height / Math.max(box.width, 1));
    setView({ x: x - w / 2, y: y - h / 2, w: w, h: h });
  }

  function toWorld(ev) {
    var box = svg.getBoundingClientRect();
    var scale = Math.max(view.w / box.width, view.h / box.height);
    var ox = view.x + (view.w - box.width * scale) / 2, oy = view.y + (view.h - box.height * scale) / 2;
    return { x: ox + (ev.clientX - box.left) * scale, y: oy + (ev.clientY - box.top) * scale, scale: scale };
  }

  svg.addEventListener("wheel", function (ev) {
    ev.preventDefault();
    var at = toWorld(ev), f = ev.deltaY > 0 ? 1.2 : 1 / 1.2;
    setView({ x: at.x - (at.x - view.x) * f, y: at.y - (at.y - view.y) * f, w: view.w * f, h: view.h * f });
  }, { passive: false });

  var drag = null;
  svg.addEventListener("pointerdown", function (ev) {
    drag = { x: ev.clientX, y: ev.clientY, view: view, moved: false, scale: toWorld(ev).scale };
  });
  window.addEventListener("pointermove", function (ev) {
    if (!drag) return;
    var dx = ev.clientX - drag.x, dy = ev.clientY - drag.y;
    if (!drag.moved && Math.hypot(dx, dy) < 4) return;
    drag.moved = true;
    svg.classList.add("dragging");
    setView({ x: drag.view.x - dx * drag.scale, y: drag.view.y - dy * drag.scale, w: drag.view.w, h: drag.view.h });
  });
  window.addEventListener("pointerup", function () {
    svg.classList.remove("dragging");
    if (drag && drag.moved) { drag.suppress = true; setTimeout(function () { drag = null; }, 0); } else drag = null;
  });

  svg.addEventListener("click", function (ev) {
    if (drag && drag.suppress) return;
    var unit = ev.target.closest("[data-unit]");
    if (unit) { selectUnit(byName.get(unit.getAttribute("data-unit")), false); return; }
    var group = ev.target.closest("[data-group]");
    if (group) toggleGroup(groupByKey.get(group.getAttribute("data-group")));
  });

  // ------------------------------------------------------------------ actions

  function toggleGroup(gi) {
    if (state.expanded.has(gi) || state.auto.has(gi)) {
      state.expanded.delete(gi); state.auto.delete(gi);
      if (state.selectedGroup === gi) state.selectedGroup = null;
    } else {
      state.expanded.add(gi);
      state.selectedGroup = gi;
      showGroup(gi);
    }
    render();
  }

  function selectUnit(i, centre) {
    if (i === undefined || i === null) return;
    var gi = units[i].group;
    if (!state.expanded.has(gi) && !state.auto.has(gi)) state.expanded.add(gi);
    state.selected = i;
    state.selectedGroup = null;
    render();
    showUnit(i);
    if (centre && placed.where[i]) centreOn(placed.where[i].x, placed.where[i].y, Math.min(view.w, 900));
  }

  // ------------------------------------------------------------------ the panel (#details)

  function unitButton(i, parent) {
    var b = htmlEl("button", parent, units[i].name);
    b.type = "button";
    b.setAttribute("data-goto", units[i].name);
    b.title = unitTitle(units[i]);
    return b;
  }

  function connectionTable(list, other, title, parent) {
    htmlEl("h3", parent, title + " (" + list.length + ")");
    if (!list.length) { htmlEl("p", parent, "none", "note"); return; }
    var table = htmlEl("table", parent);
    table.className = title.toLowerCase();
    var head = htmlEl("tr", htmlEl("thead", table));
    [other, "weight", "sign", "declared at"].forEach(function (h) { htmlEl("th", head, h); });
    var body = htmlEl("tbody", table);
    list.forEach(function (ei) {
      var e = edges[ei], row = htmlEl("tr", body);
      if (e.mark) row.className = e.mark;
      row.setAttribute("data-edge", units[e.from].name + ">" + units[e.to].name);
      var cell = htmlEl("td", row);
      unitButton(other === "from" ? e.from : e.to, cell);
      htmlEl("div", cell, unitTitle(units[other === "from" ? e.from : e.to]), "kind-note");
      htmlEl("td", row, e.text, "num");
      htmlEl("td", row, e.kind === "injection" ? "injection " + e.rule : (e.sign || "") + (e.twin ? " (twin copy)" : ""));
      var loc = htmlEl("td", row, e.loc, "mono");
      if (e.mark) htmlEl("div", loc, e.mark + (e.change ? ": " + e.change : ""), e.mark === "changed" ? "change" : e.mark);
    });
  }

  function tracePlot(trace, parent) {
    var lo = trace.lo || trace.v, hi = trace.hi || trace.v;
    var vals = lo.concat(hi).filter(function (x) { return x !== null; });
    if (!vals.length) { htmlEl("p", parent, "recorded, but not finite", "note"); return; }
    var min = Math.min.apply(null, vals), max = Math.max.apply(null, vals), span = (max - min) || 1;
    var plot = svgEl("svg", { "class": "trace", viewBox: "0 0 300 90", preserveAspectRatio: "none" }, parent);
    var pts = [];
    for (var k = 0; k < lo.length; k++) {
      var x = 30 + 265 * (lo.length === 1 ? 0 : k / (lo.length - 1));
      if (lo[k] !== null) pts.push(x.toFixed(1) + "," + (80 - 70 * (lo[k] - min) / span).toFixed(1));
      if (hi[k] !== null && trace.hi) pts.push(x.toFixed(1) + "," + (80 - 70 * (hi[k] - min) / span).toFixed(1));
    }
    svgEl("polyline", { points: pts.join(" ") }, plot);
    svgEl("text", { x: 2, y: 12 }, plot, number(max));
    svgEl("text", { x: 2, y: 84 }, plot, number(min));
    var t = data.trace;
    htmlEl("p", parent, "from " + trace.source + ", " + number(t.t0) + "–" + number(t.t1) + " s of run " + t.run +
           (trace.hi ? " (min and max per bin)" : ""), "note");
  }

  function showUnit(i) {
    var u = units[i], box = document.getElementById("details");
    clear(box);
    box.setAttribute("data-unit-details", u.name);
    htmlEl("h2", box, unitTitle(u));
    htmlEl("p", box, u.name, "mono");
    if (u.mark) htmlEl("p", box, u.mark + " by the overlays", u.mark === "changed" ? "change" : u.mark);
    (u.changes || []).forEach(function (c) { htmlEl("pre", box, c); });
    var dl = htmlEl("dl", box, null, "kv");
    var g = groups[u.group];
    var own = [["kind", u.kind], ["instance", g.instance || "global"], ["module", moduleOf.get(g.instance) || ""],
               ["group", g.name || "ungrouped"]].filter(function (f) { return f[1]; });
    own.concat(u.fields || [], [["declared at", u.loc]]).forEach(function (f) {
      htmlEl("dt", dl, f[0]);
      htmlEl("dd", dl, f[1], f[0] === "declared at" ? "mono" : null);
    });
    connectionTable(inputs[i], "from", "Inputs", box);
    connectionTable(outputs[i], "to", "Outputs", box);
    var touching = u.statements || [];
    htmlEl("h3", box, "Conditions, currents and outputs (" + touching.length + ")");
    if (!touching.length) htmlEl("p", box, "none", "note");
    var list = htmlEl("ol", box);
    touching.forEach(function (pair) {
      var st = statements[pair[0]], li = htmlEl("li", list);
      htmlEl("strong", li, st.label);
      htmlEl("span", li, " " + st.kind + ", phase " + st.phase + ", " + pair[1] + " it — ", "kind-note");
      htmlEl("span", li, st.loc, "mono");
      var text = (st.when ? "when " + st.when + "\n" : "") + st.actions.join("\n");
      htmlEl("pre", li, text);
    });
    if (data.trace) {
      htmlEl("h3", box, "Trace");
      if (u.trace) tracePlot(u.trace, box);
      else htmlEl("p", box, "not recorded in run " + data.trace.run + " (nwn run --record " + u.name + ")", "note");
    }
  }

  function showGroup(gi) {
    var g = groups[gi], box = document.getElementById("details");
    clear(box);
    box.setAttribute("data-unit-details", "");
    htmlEl("h2", box, groupTitle(g));
    htmlEl("p", box, (g.instance ? "instance " + g.instance + ", " : "global, ") + g.units.length + " units", "note");
    var list = htmlEl("ol", box);
    g.units.forEach(function (i) {
      var li = htmlEl("li", list);
      unitButton(i, li);
      htmlEl("span", li, " " + unitTitle(units[i]), "kind-note");
    });
  }

  document.getElementById("side").addEventListener("click", function (ev) {
    var b = ev.target.closest("[data-goto]");
    if (b) selectUnit(byName.get(b.getAttribute("data-goto")), true);
  });

  // ------------------------------------------------------------------ search

  function search(text) {
    var q = text.trim().toLowerCase();
    state.hits = [];
    if (q) {
      var isNumber = /^\d+$/.test(q);
      units.forEach(function (u, i) {
        if (u.name.toLowerCase().indexOf(q) >= 0 || u.label.toLowerCase().indexOf(q) >= 0 ||
            (isNumber && String(u.ref) === q)) state.hits.push(i);
      });
      // a recorded signal (FL.swing) stands for the units it records or reads, as for --focus
      Object.keys(data.signals || {}).forEach(function (name) {
        if (name.toLowerCase() === q) state.hits = data.signals[name].concat(state.hits);
      });
      state.hits = state.hits.filter(function (i, k, all) { return all.indexOf(i) === k; });
    }
    state.hitSet = new Set(state.hits);
    var hitGroups = new Set(state.hits.map(function (i) { return units[i].group; }));
    state.auto = hitGroups.size <= AUTO_EXPAND ? hitGroups : new Set();
    render();
    var box = document.getElementById("search-box"), list = document.getElementById("hits");
    box.hidden = !q;
    clear(list);
    document.getElementById("hit-count").textContent = state.hits.length + " unit" +
      (state.hits.length === 1 ? "" : "s") + " match “" + text.trim() + "”" +
      (hitGroups.size > AUTO_EXPAND ? " (groups not opened: " + hitGroups.size + " groups have matches)" : "");
    state.hits.slice(0, MAX_HITS).forEach(function (i) {
      var li = htmlEl("li", list);
      li.setAttribute("data-hit", units[i].name);
      unitButton(i, li);
      htmlEl("span", li, " " + unitTitle(units[i]), "kind-note");
    });
    if (state.hits.length > MAX_HITS) htmlEl("li", list, "… and " + (state.hits.length - MAX_HITS) + " more", "note");
  }

  var searchBox = document.getElementById("search");
  searchBox.addEventListener("input", function () { search(searchBox.value); });
  searchBox.addEventListener("keydown", function (ev) {
    if (ev.key === "Enter" && state.hits.length) selectUnit(state.hits[0], true);
  });

  // ------------------------------------------------------------------ toolbar and changes

  var changedOnly = document.getElementById("changed-only");
  changedOnly.disabled = !hasChanges;
  changedOnly.addEventListener("change", function () {
    state.changedOnly = changedOnly.checked;
    render();
    fit();
  });
  document.getElementById("expand-all").addEventListener("click", function () {
    groups.forEach(function (g, gi) { state.expanded.add(gi); });
    render(); fit();
  });
  document.getElementById("collapse-all").addEventListener("click", function () {
    state.expanded.clear(); state.auto.clear(); state.selectedGroup = null;
    render(); fit();
  });
  document.getElementById("fit").addEventListener("click", fit);

  if (hasChanges) {
    document.getElementById("changes-box").hidden = false;
    document.getElementById("changes-summary").textContent = data.changes.summary;
    var changeList = document.getElementById("changes");
    data.changes.items.forEach(function (c) {
      var li = htmlEl("li", changeList);
      li.className = c.action;
      var target = c.units.find(function (n) { return byName.has(n); });
      if (target) {
        var b = htmlEl("button", li, c.text);
        b.type = "button";
        b.setAttribute("data-goto", target);
      } else {
        htmlEl("span", li, c.text, "mono");
      }
    });
  }

  render();
  fit();
  document.documentElement.setAttribute("data-nwn-rendered", "1");
  document.documentElement.setAttribute("data-nwn-ready-ms", String(Math.round(performance.now())));
})();
