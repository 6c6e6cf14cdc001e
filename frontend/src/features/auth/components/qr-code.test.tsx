import { render, screen } from "@testing-library/react";
import jsQR from "jsqr";
import { describe, expect, it } from "vitest";
import QrCode, { qrPath } from "./qr-code";

/** Rasterise the drawn SVG (its viewBox and the dark unit squares of its path) at `scale` px per module, as
 * RGBA pixels a camera would see: the reference decoder reads those, not the encoder's matrix. */
function pixels(svg: Element, scale = 4) {
  const size = Number(svg.getAttribute("viewBox")?.split(" ")[2]);
  const dark = new Set<string>();
  for (const match of (svg.querySelector("path")?.getAttribute("d") ?? "").matchAll(/M(\d+) (\d+)h1v1h-1z/g)) {
    dark.add(`${match[1] ?? ""},${match[2] ?? ""}`);
  }
  const width = size * scale;
  const data = new Uint8ClampedArray(width * width * 4);
  for (let y = 0; y < width; y++) {
    for (let x = 0; x < width; x++) {
      const value = dark.has(`${String(Math.floor(x / scale))},${String(Math.floor(y / scale))}`) ? 0 : 255;
      data.set([value, value, value, 255], (y * width + x) * 4);
    }
  }
  return { data, width };
}

describe("QrCode", () => {
  it("draws a code that a QR decoder (jsQR) reads back as the provisioning URI", () => {
    const uri = "otpauth://totp/GaitLab:new-admin%40clinic.test?secret=GJNBYHJIQIYZ2GXYEVIMHFBES3QNNPUD&issuer=GaitLab";
    render(<QrCode text={uri} label="QR code" />);
    const { data, width } = pixels(screen.getByRole("img", { name: "QR code" }));
    expect(jsQR(data, width, width)?.data).toBe(uri);
  });

  it("draws one unit square per dark module", () => {
    expect(
      qrPath([
        [true, false],
        [false, true],
      ]),
    ).toBe("M0 0h1v1h-1zM1 1h1v1h-1z");
  });
});
