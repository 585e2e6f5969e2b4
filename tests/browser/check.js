// Injected at the end of a report page by tests/browser/run.sh: checks the layout as a
// reader at the window's width sees it and appends the verdict to the page between two marker
// lines, which `chromium --dump-dom` prints (the markers are built from parts, so this script's
// own text, also in the dump, holds neither). One problem a line; "ok" when there is none.
(function () {
  const width = window.innerWidth;
  const problems = [];
  const name = (el) => {
    const id = el.id || (el.closest("[id]") || {}).id || "";
    return el.tagName.toLowerCase() + (id ? "#" + id : "");
  };
  // Folded content (a long table's whole rows, the inputs) is checked unfolded too.
  document.querySelectorAll("details").forEach((d) => { d.open = true; });
  const page = document.documentElement.scrollWidth;
  if (page > width) problems.push("page is " + page + " px wide, window " + width + " px");
  // A box within the window, and no ancestor that scrolls it sideways.
  const fits = (el) => {
    const r = el.getBoundingClientRect();
    if (r.left < -0.5 || r.right > width + 0.5) {
      problems.push(name(el) + " spans x " + Math.round(r.left) + "-" + Math.round(r.right) + " px, window " + width + " px");
      return;
    }
    for (let a = el.parentElement; a && a !== document.body; a = a.parentElement) {
      if (a.scrollWidth > a.clientWidth + 1) {
        const overflow = getComputedStyle(a).overflowX;
        if (overflow === "auto" || overflow === "scroll" || overflow === "hidden") {
          problems.push(name(el) + " needs sideways scrolling: " + a.scrollWidth + " px in a " + a.clientWidth + " px " + name(a));
          return;
        }
      }
    }
  };
  document.querySelectorAll("table, figure").forEach(fits);
  // Every figure has a size.
  const figures = document.querySelectorAll("figure svg, figure img, img, svg");
  let drawn = 0;
  figures.forEach((el) => {
    if (el.parentElement && el.parentElement.closest("svg")) return; // part of a figure
    drawn += 1;
    const r = el.getBoundingClientRect();
    if (!(r.width > 0 && r.height > 0)) {
      problems.push(name(el) + " has no size (" + r.width + " x " + r.height + " px)");
    } else if (el.tagName.toLowerCase() === "img" && !(el.complete && el.naturalWidth > 0)) {
      problems.push(name(el) + " did not load (" + el.getAttribute("src") + ")");
    }
  });
  const tables = document.querySelectorAll("table").length;
  const out = document.createElement("pre");
  const marker = "BROWSER" + "-CHECK";
  out.textContent = marker + "-BEGIN\n" + "window " + width + " px; " + tables + " tables, " + drawn + " figures\n" +
    (problems.length ? problems.join("\n") : "ok") + "\n" + marker + "-END";
  document.body.appendChild(out);
})();
