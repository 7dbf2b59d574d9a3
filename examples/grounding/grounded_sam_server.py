#!/usr/bin/env python3
"""A reference detector service for bimanual's VPG: Grounded-SAM (Grounding DINO boxes from text
prompts, Segment Anything masks in those boxes) behind the JSON protocol of docs/grounding.md.

    POST /detect
    {"format": "bimanual-detect/1", "image": "data:image/png;base64,...", "width": W, "height": H,
     "prompts": ["mug", "handle"], "box_threshold": 0.25, "text_threshold": 0.25}
    ->
    {"detections": [{"label": "handle", "score": 0.81, "box": [x0, y0, x1, y1],
                     "mask": {"size": [H, W], "counts": [...]}}]}

Masks are COCO run-length encoded, uncompressed: runs over the pixels in column-major order (down
each column, then the next), alternating background / mask, starting with a background run.

Requirements (not installed by bimanual): torch, numpy, Pillow, the Grounding DINO package
(`groundingdino`) with its config and checkpoint, and `segment_anything` with a SAM checkpoint, e.g.

    python3 grounded_sam_server.py --port 8000 \
        --dino-config GroundingDINO_SwinT_OGC.py --dino-checkpoint groundingdino_swint_ogc.pth \
        --sam-checkpoint sam_vit_h_4b8939.pth --sam-model vit_h --device cuda

and point VPG at it: bimanual-ground --detector http://127.0.0.1:8000/detect ...
Each prompt is run on its own, so every detection's label is exactly the prompt that found it.
"""

import argparse
import base64
import io
import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


def rle_counts(mask):
    """COCO uncompressed RLE counts of a boolean HxW numpy mask (column-major, background first)."""
    import numpy as np

    flat = np.asarray(mask, dtype=np.uint8).flatten(order="F")
    if flat.size == 0:
        return []
    changes = np.flatnonzero(np.diff(flat)) + 1
    edges = np.concatenate(([0], changes, [flat.size]))
    counts = [int(b - a) for a, b in zip(edges[:-1], edges[1:])]
    if flat[0] == 1:
        counts.insert(0, 0)  # the first run is always background
    return counts


class GroundedSam:
    """Loads Grounding DINO and SAM once; `detect` answers one protocol request."""

    def __init__(self, args):
        import torch
        from groundingdino.util.inference import load_model
        from segment_anything import SamPredictor, sam_model_registry

        self.torch = torch
        self.device = args.device
        self.dino = load_model(args.dino_config, args.dino_checkpoint, device=args.device)
        sam = sam_model_registry[args.sam_model](checkpoint=args.sam_checkpoint).to(args.device)
        self.sam = SamPredictor(sam)
        self.lock = threading.Lock()  # the models are not re-entrant

    def detect(self, request):
        import numpy as np
        import groundingdino.datasets.transforms as T
        from groundingdino.util.inference import predict
        from PIL import Image

        url = request["image"]
        if not url.startswith("data:image/") or ";base64," not in url:
            raise ValueError("image: expected a base64 data URL")
        image = Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("RGB")
        w, h = image.size
        if (w, h) != (request.get("width", w), request.get("height", h)):
            raise ValueError("width/height do not match the image")
        prompts = request["prompts"]
        if not isinstance(prompts, list) or not all(isinstance(p, str) and p for p in prompts):
            raise ValueError("prompts: expected a list of non-empty strings")
        box_threshold = float(request.get("box_threshold", 0.25))
        text_threshold = float(request.get("text_threshold", 0.25))

        transform = T.Compose([T.RandomResize([800], max_size=1333), T.ToTensor(),
                               T.Normalize([0.485, 0.456, 0.406], [0.229, 0.224, 0.225])])
        tensor, _ = transform(image, None)
        pixels = np.asarray(image)
        detections = []
        with self.lock:
            self.sam.set_image(pixels)
            for prompt in prompts:
                boxes, logits, _phrases = predict(model=self.dino, image=tensor, caption=prompt,
                                                  box_threshold=box_threshold, text_threshold=text_threshold,
                                                  device=self.device)
                if len(boxes) == 0:
                    continue
                # Grounding DINO boxes are normalised (cx, cy, w, h); SAM wants pixel (x0, y0, x1, y1).
                scale = self.torch.tensor([w, h, w, h], dtype=boxes.dtype)
                cx, cy, bw, bh = (boxes * scale).unbind(-1)
                xyxy = self.torch.stack([cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2], dim=-1)
                for box, score in zip(xyxy.tolist(), logits.tolist()):
                    masks, _scores, _ = self.sam.predict(box=np.array(box), multimask_output=False)
                    mask = masks[0].astype(bool)
                    if not mask.any():
                        continue
                    detections.append({
                        "label": prompt,
                        "score": float(max(0.0, min(1.0, score))),
                        "box": [max(0.0, box[0]), max(0.0, box[1]), min(float(w), box[2]), min(float(h), box[3])],
                        "mask": {"size": [h, w], "counts": rle_counts(mask)},
                    })
        return {"detections": detections}


def make_handler(engine):
    class Handler(BaseHTTPRequestHandler):
        def _send(self, status, payload):
            body = json.dumps(payload).encode()
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def do_POST(self):  # noqa: N802 (http.server's naming)
            if self.path.split("?")[0] != "/detect":
                self._send(404, {"error": {"message": "POST /detect"}})
                return
            try:
                length = int(self.headers.get("Content-Length", "0"))
                request = json.loads(self.rfile.read(length))
                if request.get("format") != "bimanual-detect/1":
                    raise ValueError('format: expected "bimanual-detect/1"')
                self._send(200, engine.detect(request))
            except (ValueError, KeyError, TypeError) as e:
                self._send(400, {"error": {"message": str(e)}})
            except Exception as e:  # the engine failed: the client may retry
                self._send(503, {"error": {"message": "detector failed: %s" % e}})

        def log_message(self, fmt, *args):
            pass

    return Handler


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=8000)
    p.add_argument("--dino-config", required=True)
    p.add_argument("--dino-checkpoint", required=True)
    p.add_argument("--sam-checkpoint", required=True)
    p.add_argument("--sam-model", default="vit_h")
    p.add_argument("--device", default="cuda")
    args = p.parse_args()
    server = ThreadingHTTPServer((args.host, args.port), make_handler(GroundedSam(args)))
    print("Grounded-SAM detector on http://%s:%d/detect" % (args.host, args.port), flush=True)
    server.serve_forever()


if __name__ == "__main__":
    main()
