import { useMemo } from "react";
import { encode } from "uqr";

/** SVG path of the dark modules of a QR code matrix (one unit square per module). */
export function qrPath(modules: readonly (readonly boolean[])[]): string {
  const parts: string[] = [];
  modules.forEach((row, y) => {
    row.forEach((dark, x) => {
      if (dark) parts.push(`M${String(x)} ${String(y)}h1v1h-1z`);
    });
  });
  return parts.join("");
}

/**
 * `text` as a QR code (SVG, dark on white whatever the page's colours, with the 4-module quiet zone that
 * phone cameras need). Loaded lazily with its encoder (uqr), only on the authenticator page.
 */
export default function QrCode({ text, label, sizePx = 208 }: { text: string; label: string; sizePx?: number }) {
  const { size, data } = useMemo(() => encode(text, { ecc: "M", border: 4 }), [text]);
  return (
    <svg
      role="img"
      aria-label={label}
      width={sizePx}
      height={sizePx}
      viewBox={`0 0 ${String(size)} ${String(size)}`}
      shapeRendering="crispEdges"
      className="qr-code"
    >
      <rect width={size} height={size} fill="#fff" />
      <path d={qrPath(data)} fill="#000" />
    </svg>
  );
}
