/*
 * A Web Worker for pages opened from the file system, where browsers refuse `new Worker(file:...)`:
 * the worker's script runs in a hidden iframe instead, and messages go through `postMessage`.
 * Material's offline plugin loads such a shim (its own, "iframe-worker", from a CDN) unless the
 * site provides one; this one is the project's, so that the built site needs no network.
 * Over http(s) it does nothing: the browser's own Worker is used.
 */
(function () {
  "use strict";
  if (location.protocol !== "file:" || typeof document === "undefined") return;
  var next = 0;
  function IframeWorker(url) {
    var worker = this, id = "iframe-worker-" + next++, listeners = [], queue = [], frame = null;
    worker.onmessage = null;
    worker.onerror = null;
    function deliver(data) {
      var event = { data: data, target: worker };
      if (typeof worker.onmessage === "function") worker.onmessage(event);
      listeners.forEach(function (fn) { fn(event); });
    }
    window.addEventListener("message", function (e) {
      var d = e.data;
      if (frame && e.source === frame.contentWindow && d && d.__iframeWorker === id && !d.ready) deliver(d.data);
    });
    function start() {
      frame = document.createElement("iframe");
      frame.hidden = true;
      frame.setAttribute("aria-hidden", "true");
      var src = new URL(url, location.href).href;
      frame.srcdoc =
        "<!doctype html><script>" +
        "var __id=" + JSON.stringify(id) + ";" +
        // The worker's postMessage(data) goes to the page; the page's postMessage(data, "*") to the
        // iframe keeps the browser's own (the srcdoc frame shares the page's origin).
        "var __native=self.postMessage;" +
        "self.postMessage=function(d){if(arguments.length>1)return __native.apply(self,arguments);" +
        "parent.postMessage({__iframeWorker:__id,data:d},'*')};" +
        "self.importScripts=function(){throw new Error('importScripts is not available in this worker shim')};" +
        "<\/script><script src=" + JSON.stringify(src) + "><\/script>" +
        "<script>parent.postMessage({__iframeWorker:__id,ready:true},'*')<\/script>";
      window.addEventListener("message", function (e) {
        if (e.source === frame.contentWindow && e.data && e.data.__iframeWorker === id && e.data.ready) {
          var pending = queue;
          queue = null;
          pending.forEach(function (d) { frame.contentWindow.postMessage(d, "*"); });
        }
      });
      document.body.appendChild(frame);
    }
    worker.postMessage = function (data) {
      if (queue) queue.push(data);
      else frame.contentWindow.postMessage(data, "*");
    };
    worker.addEventListener = function (type, fn) { if (type === "message") listeners.push(fn); };
    worker.removeEventListener = function (type, fn) {
      if (type === "message") listeners = listeners.filter(function (f) { return f !== fn; });
    };
    worker.terminate = function () { if (frame) frame.remove(); };
    if (document.body) start();
    else document.addEventListener("DOMContentLoaded", start);
  }
  window.Worker = IframeWorker;
})();
