/** Clinic settings. The API has no endpoints for them yet: this page says what exists today. */
export function SettingsView() {
  return (
    <div className="stack">
      <section className="card" aria-labelledby="sensors-title">
        <h2 id="sensors-title">Sensors (MAC address → location)</h2>
        <p className="notice" role="note">
          Pending: the back end has no clinic sensor registry yet. Until it does, sensors named by their
          location (<code>left_shank</code>, …) are proposed automatically, and sensors named{" "}
          <code>device_&lt;MAC&gt;</code> are mapped to a location in the upload wizard, per recording.
        </p>
      </section>
      <section className="card" aria-labelledby="templates-title">
        <h2 id="templates-title">Column-mapping templates</h2>
        <p className="notice" role="note">
          Pending: the importers recognise the canonical CSV, APDM .h5, MetaBase exports, HuGaDB and wide
          tables by themselves; saved templates for other column layouts need an API that does not exist yet.
        </p>
      </section>
    </div>
  );
}
