// SPDX-License-Identifier: GPL-3.0-or-later
// The studio's JSON API (docs/STUDIO.md). Every failure becomes an Error carrying the server's message.

async function parse(res) {
  let body = null;
  try { body = await res.json(); } catch { /* not JSON */ }
  if (!res.ok) throw new Error(body && body.error ? body.error : `HTTP ${res.status}`);
  return body;
}

export const getJSON = (url) => fetch(url, { cache: 'no-store' }).then(parse);

export const sendJSON = (method, url, data) =>
  fetch(url, { method, headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(data) }).then(parse);

// Uploads a File as multipart; onProgress(fraction) follows the bytes sent. Resolves to the
// server's answer (an ingest job, or "unchanged" when the file is already in the repository).
export function upload(file, { characterClass = 'auto', onProgress = () => {} } = {}) {
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    const q = characterClass && characterClass !== 'auto' ? `?class=${encodeURIComponent(characterClass)}` : '';
    xhr.open('POST', `/api/upload${q}`);
    xhr.upload.onprogress = (e) => { if (e.lengthComputable) onProgress(e.loaded / e.total); };
    xhr.onload = () => {
      let body = null;
      try { body = JSON.parse(xhr.responseText); } catch { /* not JSON */ }
      if (xhr.status >= 200 && xhr.status < 300) resolve(body);
      else reject(new Error(body && body.error ? body.error : `HTTP ${xhr.status}`));
    };
    xhr.onerror = () => reject(new Error('upload failed: the server is not reachable'));
    const form = new FormData();
    form.append('file', file, file.name);
    xhr.send(form);
  });
}

// Polls a job until it finishes; onUpdate(job) on every poll. Resolves to the final job.
export async function waitForJob(id, onUpdate = () => {}, intervalMs = 300) {
  for (;;) {
    const job = await getJSON(`/api/jobs/${id}`);
    onUpdate(job);
    if (!['queued', 'running'].includes(job.state)) return job;
    await new Promise((r) => setTimeout(r, intervalMs));
  }
}

export const cancelJob = (id) => sendJSON('POST', `/api/jobs/${id}/cancel`, {});
