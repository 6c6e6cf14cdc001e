import { useId, useState, type SyntheticEvent } from "react";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { formatDateTime } from "@/lib/format";
import { useDeleteSensor, usePutSensor, useSensorAssignments } from "../api/settings";
import { KNOWN_LOCATIONS, locationLabel, normaliseDeviceId } from "../mapping";

function LocationSelect({
  id,
  value,
  onChange,
  disabled,
}: {
  id: string;
  value: string;
  onChange: (location: string) => void;
  disabled?: boolean;
}) {
  const options = (KNOWN_LOCATIONS as readonly string[]).includes(value) || value === "" ? KNOWN_LOCATIONS : [value, ...KNOWN_LOCATIONS];
  return (
    <select id={id} value={value} disabled={disabled} onChange={(e) => onChange(e.target.value)}>
      {value === "" && <option value="">choose a location</option>}
      {options.map((loc) => (
        <option key={loc} value={loc}>
          {locationLabel(loc)}
        </option>
      ))}
    </select>
  );
}

/**
 * The clinic's sensors (MAC / serial → location): remembered from confirmed uploads; an admin (`canEdit`)
 * changes, forgets and adds them here, everyone else sees the list.
 */
export function SensorAssignments({ canEdit }: { canEdit: boolean }) {
  const id = useId();
  const sensors = useSensorAssignments();
  const put = usePutSensor();
  const remove = useDeleteSensor();
  const [deviceId, setDeviceId] = useState("");
  const [location, setLocation] = useState("");
  const normalised = normaliseDeviceId(deviceId);

  function add(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    if (normalised === null || location === "") return;
    put.mutate(
      { deviceId: normalised, location },
      {
        onSuccess: () => {
          setDeviceId("");
          setLocation("");
        },
      },
    );
  }

  return (
    <section className="card" aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>Sensors (MAC address → location)</h2>
      <p className="muted">
        When you confirm the locations of an upload&apos;s sensors, each device is remembered here; the next
        upload from the same device proposes its location.{canEdit && " You can correct or forget a device here."}
      </p>
      {sensors.isPending && <Spinner label="Loading the sensors…" />}
      {sensors.isError && <ErrorMessage error={sensors.error} title="Could not load the sensors" />}
      {sensors.data &&
        (sensors.data.items.length === 0 ? (
          <p>No sensors yet.</p>
        ) : (
          <div className="table-wrap">
            <table className="table">
              <thead>
                <tr>
                  <th scope="col">Device</th>
                  <th scope="col">Location</th>
                  <th scope="col">Last set</th>
                  {canEdit && (
                    <th scope="col">
                      <span className="visually-hidden">Actions</span>
                    </th>
                  )}
                </tr>
              </thead>
              <tbody>
                {sensors.data.items.map((s, i) => (
                  <tr key={s.device_id}>
                    <th scope="row">
                      <code>{s.device_id}</code>
                    </th>
                    <td>
                      {canEdit ? (
                        <>
                          <label className="visually-hidden" htmlFor={`${id}-loc-${String(i)}`}>
                            Location of {s.device_id}
                          </label>
                          <LocationSelect
                            id={`${id}-loc-${String(i)}`}
                            value={s.location}
                            disabled={put.isPending}
                            onChange={(loc) => put.mutate({ deviceId: s.device_id, location: loc })}
                          />
                        </>
                      ) : (
                        locationLabel(s.location)
                      )}
                    </td>
                    <td>{formatDateTime(s.updated_at)}</td>
                    {canEdit && (
                      <td>
                        <button
                          type="button"
                          className="button button--secondary"
                          disabled={remove.isPending}
                          onClick={() => remove.mutate(s.device_id)}
                        >
                          Forget <span className="visually-hidden">{s.device_id}</span>
                        </button>
                      </td>
                    )}
                  </tr>
                ))}
              </tbody>
            </table>
          </div>
        ))}
      {canEdit && (
        <form className="form" onSubmit={add} aria-label="Add a sensor">
          <div className="form-grid">
            <div className="field">
              <label htmlFor={`${id}-device`}>Device MAC or serial</label>
              <input
                id={`${id}-device`}
                value={deviceId}
                placeholder="EB:94:2C:ED:94:72"
                aria-invalid={deviceId !== "" && normalised === null}
                onChange={(e) => setDeviceId(e.target.value)}
              />
              {deviceId !== "" && normalised === null && (
                <p className="field-error">Letters, digits and . _ : - only (a MAC has 12 hex digits).</p>
              )}
            </div>
            <div className="field">
              <label htmlFor={`${id}-location`}>Location</label>
              <LocationSelect id={`${id}-location`} value={location} onChange={setLocation} />
            </div>
          </div>
          <button
            type="submit"
            className="button button--primary"
            disabled={normalised === null || location === "" || put.isPending}
          >
            Save the sensor
          </button>
        </form>
      )}
      {put.isError && <ErrorMessage error={put.error} title="Could not save the sensor" />}
      {remove.isError && <ErrorMessage error={remove.error} title="Could not forget the sensor" />}
    </section>
  );
}
