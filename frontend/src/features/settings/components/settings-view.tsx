import { ErrorMessage, TOTP_REQUIRED } from "@/components/error-message";
import { useMe } from "@/features/auth";
import { AccessControl } from "./access-control";
import { AuditTrail } from "./audit-trail";
import { ColumnTemplates } from "./column-templates";
import { SensorAssignments } from "./sensor-assignments";
import { TrendSettingsCard } from "./trend-settings";

/** Only clinic admins change the settings (the API answers 403 to anyone else). */
export const READ_ONLY_NOTICE = "Only clinic admins can change settings.";

/**
 * Clinic settings: the sensor registry and the column-mapping templates. Everyone signed in sees them (the
 * upload wizard uses them); only admins get the editing controls. Until the role is known the page stays
 * read-only rather than offering controls that may be refused.
 */
export function SettingsView() {
  const me = useMe();
  const canEdit = me.data?.role === "admin";
  // An admin's session opened without a code: every settings request would be refused (403 totp_required),
  // so say it once, with the way out, instead of once per card.
  if (canEdit && me.data && !me.data.mfa) {
    return (
      <ErrorMessage
        error={{
          error: TOTP_REQUIRED,
          detail: "This session was opened with the password alone, so it has no admin rights.",
        }}
        title="Admin rights need a sign-in with a code"
      />
    );
  }
  return (
    <div className="stack">
      {me.data && !canEdit && (
        <div className="notice" role="note">
          <p>
            <strong>{READ_ONLY_NOTICE}</strong> You can see the clinic&apos;s sensors and templates; ask an admin to
            add or change them.
          </p>
          <p>
            Confirming the sensor locations of an upload still teaches the clinic its sensors: the next upload from
            the same devices proposes their locations.
          </p>
        </div>
      )}
      <SensorAssignments canEdit={canEdit} />
      <ColumnTemplates canEdit={canEdit} />
      <TrendSettingsCard canEdit={canEdit} />
      {canEdit && me.data && <AccessControl selfId={me.data.id} />}
      {canEdit && <AuditTrail />}
    </div>
  );
}
