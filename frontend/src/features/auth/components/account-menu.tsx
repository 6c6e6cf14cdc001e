import { Link, useNavigate } from "react-router";
import { AUTHENTICATOR_PATH } from "@/lib/paths";
import { useCachedMe, useSignOut } from "../api/auth";

/** Name of the signed-in user, their authenticator set-up and a sign-out button (header). Reads the cache only. */
export function AccountMenu() {
  const me = useCachedMe();
  const signOut = useSignOut();
  const navigate = useNavigate();
  if (!me.data) return null;
  return (
    <div className="account-menu">
      <span className="account-menu__name">{me.data.display_name}</span>
      <Link className="account-menu__link" to={AUTHENTICATOR_PATH}>
        Authenticator app
      </Link>
      <button
        type="button"
        className="button button--on-dark"
        disabled={signOut.isPending}
        onClick={() => signOut.mutate(undefined, { onSettled: () => void navigate("/sign-in") })}
      >
        Sign out
      </button>
    </div>
  );
}
